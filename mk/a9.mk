# The Cortex-A9 cost model (docs/a9-model.md): the armhf build under qemu-arm
# with TCG plugins built from Debian's qemu source package, counts turned into
# time at 667 MHz. Writes $(BUILD)/a9/report.json and $(BUILD)/a9/table.md.
#
#   make a9-model               the small frame set (make test runs this)
#   make a9-model A9_SET=full   every rendered scene and real photo
#   make a9-calibrate           7-Zip's benchmark (Debian's armhf 7zip) through the model,
#                               into $(BUILD)/a9/calibration.json, beside the recorded one
#   make a9-calibration-update  record that run as tools/a9/calibration.json, on purpose
# The model runs with the recorded calibration, so its figures depend only on
# instruction and cache counts: 7-Zip sizes its decompression loop by the speed
# it measures, so a calibration taken on a busy host differs (docs/a9-model.md).
A9_SET ?= small
A9_OUT := $(BUILD)/a9
A9_CALIBRATION := tools/a9/calibration.json

.PHONY: a9-plugins a9-model a9-calibrate a9-calibration-update

a9-plugins:
	tools/a9/qemu-plugins.sh $(A9_OUT)/plugins

a9-calibrate: a9-plugins
	python3 tools/a9/model.py calibrate --build $(BUILD) --recorded $(A9_CALIBRATION)

a9-calibration-update: a9-calibrate
	cp $(A9_OUT)/calibration.json $(A9_CALIBRATION)

# Re-configures both trees: ones made before tools/a9/ existed do not know it.
a9-model: a9-plugins $(BUILD)/CMakeCache.txt
	cmake -S . -B $(BUILD) > /dev/null
	cmake --build $(BUILD) -j $(JOBS) --target zynqtag-render zt-a9-prepare zt-a9-frames
	cmake -S . -B $(BUILD_ARM) -DCMAKE_BUILD_TYPE=$(CMAKE_TYPE) \
	      -DCMAKE_TOOLCHAIN_FILE=$(CURDIR)/cmake/armhf-toolchain.cmake > /dev/null
	cmake --build $(BUILD_ARM) -j $(JOBS) --target zt-a9-frames
	python3 tools/a9/model.py run --build $(BUILD) --armhf $(BUILD_ARM) --set $(A9_SET) \
	        --host-check --calibration $(A9_CALIBRATION)

# make test runs it as one of its steps (the small set)
TEST_STEPS += a9-model
