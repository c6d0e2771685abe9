# The VM bench (tests/vm/): boots Debian's armhf 6.1 and 6.12 kernels in
# qemu-system-arm with the driver's hardware model and runs v4l2-compliance,
# a v4l2-ctl pipeline compared with the CPU backend, stress and fault tests.
#
#   make vm-test                 both kernels
#   make vm-test KERNELS=6.12    one kernel
# It needs the host build (build/bin/zynqtag-planes) and, for the guest
# hooks of tests/vm/guest.d/, the armhf build (make armhf) and node-mavlink
# (make track-npm, the decoder of the track hook's messages).
.PHONY: vm-test

vm-test: kernel build armhf track-npm
	tests/vm/run.sh $(KERNELS)

# One kernel per make test step, so each has its own verdict in the summary.
vm-test-%:
	@$(MAKE) --no-print-directory vm-test KERNELS=$*

TEST_STEPS += $(addprefix vm-test-,$(KERNELS))
