# The host tests again under sanitizers (cmake/sanitize.cmake), so memory and
# threading errors fail `make test`:
#
#   make sanitize        both of the below
#   make sanitize-asan   build-asan/: everything with ASan + UBSan, the host
#                        ctest suites run there
#   make sanitize-tsan   build-tsan/: everything with TSan, the threaded tests
#                        (detector worker pool, pipelined accelerator, HLS
#                        DATAFLOW threads) run there
#
# A report aborts the test (-fno-sanitize-recover=all, halt_on_error), so the
# step fails with the report in ctest's output. Suppressions: none (third-party
# code would get them here, each with its reason).
#
# Not run under sanitizers, and why:
#   format.*, planes.polar_constants_derived      scripts over the sources, no project code runs
#   planes.optimized_loops_vectorize*, *_lanes_*  compile checks of the vectorizer's report
#   planes.armhf_matches_host, armhf.*            armhf binaries under qemu-arm (not sanitized)
#   install.*                                     builds an outside example against the install
#                                                 (it would need the sanitizer flags itself)
#   accel.bench_runs                              a benchmark; its run is checked in the plain build
#   hls.tcl_flow_dry_run, hls.make_without_tools, scripts and a CMake re-run over the sources
#   hls.regmap_catches_altered_copy
#   fuzz.*                                        the fuzz build has ASan + UBSan already
#   sweeps that repeat code a smaller test runs,  minutes each under ASan, no new code:
#   over more pairs, scenes, sizes or families    PixelMath.PolarWithinDocumentedBounds-
#                                                 Exhaustive (66.6 M pairs; the sampled
#                                                 SinglePlaneForms runs), Detect.NoiseAndBlur,
#                                                 .SmallTagsDownTo15Pixels, .Perspective*,
#                                                 .NoFalsePositives*, the Families sweep beyond
#                                                 tag36h11/tag16h5/tagCircle21h7/
#                                                 tagStandard41h12, DetectRates.*, PoseRandom.*,
#                                                 hls.csim (hls.csim_cosim_set runs the core),
#                                                 hls.csim_max_frame, hls.csim_threaded_640x480
ASAN_BUILD ?= build-asan
TSAN_BUILD ?= build-tsan
SAN_TYPE   ?= Release
SAN_EXCLUDE := ^(format\.|planes\.(polar_constants_derived|optimized_|armhf_)|armhf\.|install\.|accel\.bench_runs$$|hls\.(tcl_flow_dry_run|make_without_tools|regmap_catches_altered_copy|csim|csim_max_frame|csim_threaded_640x480)$$|fuzz\.|PixelMath\.PolarWithinDocumentedBoundsExhaustive$$|Detect\.(NoiseAndBlur|SmallTagsDownTo15Pixels|PerspectiveUpTo60Degrees|NoFalsePositivesOnTagFreeImages)$$|DetectRates\.|PoseRandom\.|All/Families\..*"(tag36h10|tag25h9|tagStandard52h13|tagCustom48h12|tagCircle49h12)")
# The threaded tests: every accelerator test (the CPU backend's pipeline runs on
# a worker thread), the detector with a worker pool, and the HLS core's
# DATAFLOW processes as threads over FIFOs.
TSAN_TESTS := ^(AccelCpu\.|accel\.(c_api|no_heap_allocation_steady_state)$$|Detect\.WorkerPoolGivesTheSameDetections$$|DetectAlloc\.|hls\.(csim_threaded|csim_fifo_depth_1)$$)

SAN_ENV := ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:check_initialization_order=1 \
           UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
           TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1

.PHONY: sanitize sanitize-asan sanitize-tsan

sanitize: sanitize-asan sanitize-tsan

sanitize-asan:
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=$(SAN_TYPE) -DZT_SANITIZE=address,undefined \
	      > /dev/null
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && $(SAN_ENV) ctest --output-on-failure --no-label-summary -j $(JOBS) -E '$(SAN_EXCLUDE)'

sanitize-tsan:
	cmake -S . -B $(TSAN_BUILD) -DCMAKE_BUILD_TYPE=$(SAN_TYPE) -DZT_SANITIZE=thread > /dev/null
	cmake --build $(TSAN_BUILD) -j $(JOBS) --target zt_test_accel zt_test_accel_c_api \
	      zt_test_accel_no_alloc zt-test-detect zt-test-detect-alloc zt_hls_csim
	cd $(TSAN_BUILD) && $(SAN_ENV) ctest --output-on-failure --no-label-summary -j $(JOBS) -R '$(TSAN_TESTS)'

# Not yet a make test step (TEST_STEPS += sanitize-asan sanitize-tsan): the two
# runs have not been completed on the shared development machine, so neither
# their cost nor a clean result is measured (docs/testing.md).
