# HLS core (hls/): its C simulation and register-map check, without the Xilinx
# tools: ctest's "hls" label, run as its own make test step (the ctest step
# leaves that label out). The Vitis/Vivado flows are `make -C hls ip|bitstream`.
#
# XILINX_HLS_INCLUDE=<checkout of Xilinx/HLS_arbitrary_Precision_Types>/include
# also builds and runs the C simulation against Xilinx's own headers (CMake's
# ZT_XILINX_HLS_INCLUDE, kept in the build tree's cache; XILINX_HLS_INCLUDE=
# clears it). Without it those tests are listed as not run (docs/hls.md).

# zt_hls_all: every program the "hls" tests run (tests/hls/CMakeLists.txt).
HLS_CSIM_TARGETS := zt_hls_all
HLS_CMAKE_ARGS := $(if $(filter undefined,$(origin XILINX_HLS_INCLUDE)),,\
                    "-DZT_XILINX_HLS_INCLUDE=$(abspath $(XILINX_HLS_INCLUDE))")

# Re-configures first: a build tree made before tests/hls/ existed does not know it.
hls-csim: $(BUILD)/CMakeCache.txt
	cmake -S . -B $(BUILD) $(HLS_CMAKE_ARGS) > /dev/null
	cmake --build $(BUILD) -j $(JOBS) --target $(HLS_CSIM_TARGETS)
	cd $(BUILD) && ctest --output-on-failure -L hls

TEST_STEPS += hls-csim
