# Device tree (devicetree/): the binding, the board overlays, the QEMU
# virt bench tree, and their validation.
#
#   make dtbs         overlays (build/devicetree/*.dtbo) and the VM tree
#   make dtbs-check   dt-doc-validate the binding; dt-validate the binding's
#                     example, every overlay applied to a Zynq-7000 base,
#                     the test trees (positive and negative) and the VM tree
#
# Sources: devicetree/include/zynqtag-core.dtsi is the node, written once;
# zynq/*.dtso wrap it in the FPGA-region and amba fragments; vm/make-vm-dtb.sh
# puts it into QEMU's virt tree. The frame maxima come from
# include/zynqtag/pixel.h. dtc warnings fail the build.

DT_SRC   := devicetree
DT_OUT   := $(BUILD)/devicetree
DT_BOARDS := zynqtag-snickerdoodle zynqtag-snickerdoodle-black
DT_DTBOS := $(DT_BOARDS:%=$(DT_OUT)/%.dtbo)
DT_BINDING := $(DT_SRC)/bindings/media/zynqtag,fpga-core.yaml
DT_VM_BASE := $(DT_OUT)/vm/virt-base.dtb
DT_VM_DTB  := $(DT_OUT)/vm/virt-zynqtag.dtb

ZT_PIXEL_H := include/zynqtag/pixel.h
DT_MAX_W := $(shell awk '$$1 ~ /define$$/ && $$2 == "ZT_MAX_WIDTH" { print $$3 }' $(ZT_PIXEL_H))
DT_MAX_H := $(shell awk '$$1 ~ /define$$/ && $$2 == "ZT_MAX_HEIGHT" { print $$3 }' $(ZT_PIXEL_H))

DT_CPP = cpp -nostdinc -undef -D__DTS__ -x assembler-with-cpp \
	-I $(DT_SRC)/include -I $(DT_SRC)/zynq -I $(DT_SRC)/tests \
	-DZT_MAX_WIDTH=$(DT_MAX_W) -DZT_MAX_HEIGHT=$(DT_MAX_H)
DT_DEPS := $(wildcard $(DT_SRC)/include/*) $(wildcard $(DT_SRC)/zynq/*.dtsi) $(ZT_PIXEL_H)

# cpp, then dtc; any dtc warning is an error. $(1): extra dtc flags.
define dt_compile
	@mkdir -p $(dir $@)
	$(DT_CPP) $(DT_CPP_EXTRA) -MD -MT $@ -MF $@.d -o $@.pp $<
	dtc $(1) -I dts -O dtb -o $@ $@.pp 2> $@.log || { cat $@.log >&2; rm -f $@; exit 1; }
	@if [ -s $@.log ]; then cat $@.log >&2; echo "dtc warnings are errors" >&2; rm -f $@; exit 1; fi
endef

.PHONY: dtbs dtbs-check
dtbs: $(DT_DTBOS) $(DT_VM_DTB)

$(DT_OUT)/%.dtbo: $(DT_SRC)/zynq/%.dtso $(DT_DEPS)
	$(call dt_compile,-@)

# The bench machine as tests/vm boots it (-M virt -cpu cortex-a15 -m 512).
$(DT_VM_BASE):
	@mkdir -p $(dir $@)
	qemu-system-arm -M virt,dumpdtb=$@ -cpu cortex-a15 -m 512 -display none -nodefaults >/dev/null

$(DT_VM_DTB): $(DT_VM_BASE) $(DT_SRC)/vm/make-vm-dtb.sh $(DT_DEPS)
	$(DT_SRC)/vm/make-vm-dtb.sh $< $@

# --- dtbs-check -------------------------------------------------------------
# Mainline's zynq-7000.dtsi and the dt-bindings headers, from Debian's
# linux-source (scripts/setup.sh installs it): the base the overlays are
# applied to, and the includes of the binding's example.
DT_LINUX := $(DT_OUT)/linux
# (looked up when the recipe runs: make caches directory listings, and set-up
# may have installed the tarball after this makefile was read)
DT_LINUX_TAR = $(shell ls /usr/src/linux-source-*.tar.xz 2>/dev/null | sort -V | tail -n 1)

$(DT_LINUX)/.stamp:
	@test -n "$(DT_LINUX_TAR)" || { echo "dtbs-check: no /usr/src/linux-source-*.tar.xz (Debian package linux-source; run scripts/setup.sh)" >&2; exit 1; }
	@rm -rf $(DT_LINUX) && mkdir -p $(DT_LINUX)/dts
	@echo "  EXTRACT zynq-7000.dtsi, dt-bindings from $(DT_LINUX_TAR)"
	tar -xJf $(DT_LINUX_TAR) -C $(DT_LINUX) --strip-components=1 --wildcards \
		'*/arch/arm/boot/dts/*zynq-7000.dtsi' \
		'*/include/dt-bindings/interrupt-controller/arm-gic.h' \
		'*/include/dt-bindings/interrupt-controller/irq.h' \
		'*/include/dt-bindings/gpio/gpio.h'
	cp $$(find $(DT_LINUX)/arch -name zynq-7000.dtsi) $(DT_LINUX)/dts/
	@touch $@

DT_TEST_SRCS := $(wildcard $(DT_SRC)/tests/ok-*.dts $(DT_SRC)/tests/bad-*.dts)
DT_TESTS := $(DT_TEST_SRCS:$(DT_SRC)/tests/%.dts=$(DT_OUT)/tests/%.dtb)
DT_TEST_BASE := $(DT_OUT)/tests/zynq-base.dtb
DT_SCHEMA := $(DT_OUT)/processed-schema.json
DT_EXAMPLE := $(DT_OUT)/example/zynqtag,fpga-core.dtb

# -Wno-interrupt_provider: mainline's zynq-7000.dtsi itself trips it (its GIC
# and GPIO nodes); the kernel's build disables the same check by default.
$(DT_OUT)/tests/%.dtb: DT_CPP_EXTRA = -I $(DT_LINUX)/dts
$(DT_OUT)/tests/%.dtb: $(DT_SRC)/tests/%.dts $(DT_SRC)/tests/zynq-base.dtsi $(DT_DEPS) $(DT_LINUX)/.stamp
	$(call dt_compile,-@ -Wno-interrupt_provider)

$(DT_SCHEMA): $(DT_BINDING)
	@mkdir -p $(dir $@)
	dt-doc-validate -u $(DT_SRC)/bindings $< 2> $@.log || { cat $@.log >&2; exit 1; }
	@if [ -s $@.log ]; then cat $@.log >&2; echo "dt-doc-validate: errors" >&2; exit 1; fi
	dt-mk-schema -j -o $@ $(DT_SRC)/bindings 2> $@.log || { cat $@.log >&2; rm -f $@; exit 1; }
	@if [ -s $@.log ]; then cat $@.log >&2; rm -f $@; exit 1; fi
	@grep -q 'schemas/media/zynqtag,fpga-core.yaml#' $@ || { echo "dt-mk-schema dropped the zynqtag binding" >&2; rm -f $@; exit 1; }

$(DT_EXAMPLE): DT_CPP_EXTRA = -I $(DT_LINUX)/include
$(DT_EXAMPLE): $(DT_BINDING) $(DT_LINUX)/.stamp
	@mkdir -p $(dir $@)
	dt-extract-example $< > $@.dts
	$(DT_CPP) $(DT_CPP_EXTRA) -o $@.pp $@.dts
	dtc -@ -I dts -O dtb -o $@ $@.pp 2> $@.log || { cat $@.log >&2; rm -f $@; exit 1; }

dtbs-check: dtbs $(DT_SCHEMA) $(DT_EXAMPLE) $(DT_TEST_BASE) $(DT_TESTS)
	@$(DT_SRC)/scripts/dtbs-check.sh $(DT_OUT) $(DT_LINUX) $(ZT_PIXEL_H)

TEST_STEPS += dtbs-check

-include $(wildcard $(DT_OUT)/*.d $(DT_OUT)/tests/*.d)
