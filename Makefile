# zynqtag: top-level entry point. CMake builds the C++ parts (lib, tools, tests);
# the kernel module, device tree, HLS simulation and VM bench have their own targets.
#
#   make            build everything (programs land in build/bin/)
#   make demo       install what is missing, build, run the main job on the CPU backend
#   make test       install what is missing, build, run every test (ends with ctest's summary)

BUILD      ?= build
BUILD_ARM  ?= build-armhf
JOBS       ?= $(shell nproc)
CMAKE_TYPE ?= Release

.PHONY: all build setup demo test ctest armhf hls-csim dtbs dtbs-check kernel kernel-check \
        vm-test install clean

all: build

setup:
	@scripts/setup.sh

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(CMAKE_TYPE)

build: $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

# The library and tools cross-built for the Cortex-A9 (NEON), so the target never rots.
armhf:
	cmake -S . -B $(BUILD_ARM) -DCMAKE_BUILD_TYPE=$(CMAKE_TYPE) \
	      -DCMAKE_TOOLCHAIN_FILE=$(CURDIR)/cmake/armhf-toolchain.cmake
	cmake --build $(BUILD_ARM) -j $(JOBS)

demo: setup build
	@scripts/demo.sh $(BUILD)

ctest: build
	cd $(BUILD) && ctest --output-on-failure --no-label-summary -j $(JOBS)

-include mk/*.mk

# Every test. ctest runs last so its summary line ends the output.
test: setup build armhf $(TEST_PREREQS)
	cd $(BUILD) && ctest --output-on-failure --no-label-summary -j $(JOBS)

install: build
	cmake --install $(BUILD) $(if $(PREFIX),--prefix $(PREFIX))

clean:
	rm -rf $(BUILD) $(BUILD_ARM)
