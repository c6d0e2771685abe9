# HLS core (hls/): its C simulation and register-map check, without the Xilinx
# tools: ctest's "hls" label, run as its own make test step (the ctest step
# leaves that label out). The Vitis/Vivado flows are `make -C hls ip|bitstream`.

# zt_hls_all: every program the "hls" tests run (tests/hls/CMakeLists.txt).
HLS_CSIM_TARGETS := zt_hls_all

# Re-configures first: a build tree made before tests/hls/ existed does not know it.
hls-csim: $(BUILD)/CMakeCache.txt
	cmake -S . -B $(BUILD) > /dev/null
	cmake --build $(BUILD) -j $(JOBS) --target $(HLS_CSIM_TARGETS)
	cd $(BUILD) && ctest --output-on-failure -L hls

TEST_STEPS += hls-csim
