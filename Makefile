# zynqtag: top-level entry point. CMake builds the C++ parts (lib, tools, tests);
# the kernel module, device tree, HLS simulation and VM bench have their own targets.
#
#   make            build everything (programs land in build/bin/)
#   make demo       install what the demo needs, build, run the main job on the CPU backend
#   make test       install what the tests need, then every step of TEST_STEPS, each run
#                   even when another failed; one summary; ends with ctest's summary line
#   make fresh-check  both of the above as root in a fresh Debian 12 root (debootstrap)

SHELL      := /bin/bash
BUILD      ?= build
BUILD_ARM  ?= build-armhf
JOBS       ?= $(shell nproc)
CMAKE_TYPE ?= Release

# Tests are configured unless ZT_TESTS=OFF (make demo asks for OFF on a fresh
# tree, so it needs neither GoogleTest nor the test suite's packages); a tree
# configured without them is re-configured with them when they are asked for.
ZT_TESTS   ?= ON

.PHONY: all build setup setup-demo demo test ctest armhf hls-csim dtbs dtbs-check kernel \
        kernel-check vm-test install clean fresh-check

all: build

setup:
	@scripts/setup.sh test

setup-demo:
	@scripts/setup.sh demo

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(CMAKE_TYPE) -DBUILD_TESTING=$(ZT_TESTS)

build: $(BUILD)/CMakeCache.txt
	@if [ "$(ZT_TESTS)" = ON ] && grep -q '^BUILD_TESTING:BOOL=OFF' $(BUILD)/CMakeCache.txt; then \
	  cmake -S . -B $(BUILD) -DBUILD_TESTING=ON; fi
	cmake --build $(BUILD) -j $(JOBS)

# The library and tools cross-built for the Cortex-A9 (NEON), so the target never rots.
# OpenCV for the programs that read pictures comes from Debian's armhf packages,
# pinned in tests/vm/pins.txt and unpacked into $(ARMHF_SYSROOT) (downloaded once).
ARMHF_SYSROOT ?= $(abspath $(BUILD))/armhf-sysroot
armhf:
	ZT_ARMHF_SYSROOT=$(ARMHF_SYSROOT) tests/vm/fetch.sh sysroot
	cmake -S . -B $(BUILD_ARM) -DCMAKE_BUILD_TYPE=$(CMAKE_TYPE) \
	      -DCMAKE_TOOLCHAIN_FILE=$(CURDIR)/cmake/armhf-toolchain.cmake \
	      -DZT_ARMHF_SYSROOT=$(ARMHF_SYSROOT)
	cmake --build $(BUILD_ARM) -j $(JOBS)

demo: setup-demo
	@$(MAKE) --no-print-directory build ZT_TESTS=$(if $(wildcard $(BUILD)/CMakeCache.txt),ON,OFF)
	@scripts/demo.sh $(BUILD)

# The host suites; the HLS csim has its own step (hls-csim, label "hls").
ctest: build
	cd $(BUILD) && ctest --output-on-failure --no-label-summary -j $(JOBS) -LE '^hls$$'

# make test's steps in order; each mk/*.mk appends its own (TEST_STEPS += name,
# a make target). TEST_PREREQS is the older name of the same list.
TEST_STEPS := build armhf
-include mk/*.mk
TEST_STEPS += $(TEST_PREREQS)

# Every test: set-up first (nothing runs without it), then every step in its
# own make (so what set-up installed is seen), ctest last so its summary line
# ends the output.
test:
	@scripts/setup.sh test
	@MAKE="$(MAKE)" scripts/run-steps.sh $(TEST_STEPS) ctest

# Both README commands as a new user runs them, in a fresh Debian 12 root
# (not part of make test; needs root and the network to the Debian mirror).
fresh-check:
	@mkdir -p $(BUILD)/fresh && cp scripts/fresh-check.sh $(BUILD)/fresh/fresh-check.sh && \
	  ZT_FRESH_TOP=$(CURDIR) bash $(BUILD)/fresh/fresh-check.sh

install: build
	cmake --install $(BUILD) $(if $(PREFIX),--prefix $(PREFIX))

clean:
	rm -rf $(BUILD) $(BUILD_ARM)
