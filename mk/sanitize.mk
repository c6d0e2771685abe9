# The host tests again under sanitizers (cmake/sanitize.cmake), two make test
# steps, so memory errors, undefined behaviour and data races fail `make test`:
#
#   make sanitize        both of the below
#   make sanitize-asan   $(BUILD)/asan: ASan + UBSan, the tests labelled asan
#   make sanitize-tsan   $(BUILD)/tsan: TSan, the tests labelled tsan
#
# Each step configures its own tree at -O1 (the files the project optimizes
# further keep their -O2/-O3), builds only the programs of its tests (the
# targets zt_asan_tests / zt_tsan_tests: the library, the test programs and
# zynqtag-render, which capi.detect_pose runs; no other tool),
# runs them and prints one line starting "sanitize: " with the tests, failures
# and reports (scripts/sanitize.sh). A report aborts its test
# (-fno-sanitize-recover=all, halt_on_error=1) and fails the step.
# Suppressions: none (third-party code would get them here, each with its reason).
#
# Labelled asan (the folders' CMakeLists.txt say which, next to the tests):
#   accel    every test of zt_test_accel, accel.c_api, the no-allocation test
#   planes   zt_test_planes but its exhaustive sweep
#   detect   zt-test-detect but the sweeps below and DetectCli
#   pose     the unit tests and the thesis cases
#   capi     the detection and pose C API on a rendered scene
#   hls      the co-simulation set (sequential, threaded, 1-deep FIFOs), the
#            stand-ins, the register-map check
# Labelled tsan, the tests that run threads of the project:
#   accel    zt_test_accel (the CPU backend's pipeline is a worker thread)
#            but its sweep of synchronous calls, accel.c_api
#   detect   Detect.WorkerPool* (the same detections and clusters with 2 to 8
#            threads)
#   hls      hls.csim_threaded, hls.csim_fifo_depth_1 (DATAFLOW processes as
#            threads over FIFOs)
# Left out, and why:
#   sweeps that repeat code a smaller test runs, over more pairs, scenes,
#   sizes or families (a minute or more each under ASan, no new code):
#   PixelMath.PolarWithinDocumentedBoundsExhaustive (66.6 M pairs),
#   Detect.NoiseAndBlur, .SmallTagsDownTo15Pixels, .PerspectiveUpTo60Degrees,
#   .NoFalsePositivesOnTagFreeImages, the family sweep beyond tag36h11 and
#   tagCircle21h7, hls.csim, hls.csim_max_frame, hls.csim_threaded_640x480
#   the rate and image-set suites: DetectRates.*, RealFrames.*,
#   DegradedRenders.*, NegativeSet.*, PoseRandom.* (whole sets through
#   libapriltag and the detector: minutes in the plain build already)
#   under TSan, accel.no_heap_allocation_steady_state (90 frames through the
#   pixel loops: the slowest test under TSan, on the pipeline AccelCpu.* runs)
#   DetectAlloc.*, PoseAlloc.*: they replace malloc itself
#   (glibc's allocator interposed), which the sanitizers' runtimes own
#   the programs' own tests (cli.*, track.*, detect.cli, DetectCli.*,
#   PoseCli.*, the renderer's): they need the tools built instrumented
#   scripts and compile checks that run no project code (format.*, the
#   planes.* checks of the vectorizer's report, hls.cycle_model, ...), the
#   armhf binaries under qemu-arm, install.* (an outside build), the benchmark,
#   fuzz.* (ASan + UBSan builds of their own)
SAN_JOBS ?= $(JOBS)
ASAN_BUILD ?= $(BUILD)/asan
TSAN_BUILD ?= $(BUILD)/tsan

# LSan is on with ASan (detect_leaks); a leak fails the test as a report does.
SAN_ENV := ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:check_initialization_order=1:halt_on_error=1 \
           UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
           TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1

.PHONY: sanitize sanitize-asan sanitize-tsan

sanitize: sanitize-asan sanitize-tsan

sanitize-asan:
	@$(SAN_ENV) scripts/sanitize.sh asan+ubsan $(ASAN_BUILD) address,undefined asan zt_asan_tests $(SAN_JOBS)

sanitize-tsan:
	@$(SAN_ENV) scripts/sanitize.sh tsan $(TSAN_BUILD) thread tsan zt_tsan_tests $(SAN_JOBS)

TEST_STEPS += sanitize-asan sanitize-tsan
