# The VM bench (tests/vm/): boots Debian's armhf 6.1 and 6.12 kernels in
# qemu-system-arm with the driver's hardware model and runs v4l2-compliance,
# a v4l2-ctl pipeline compared with the CPU backend, stress and fault tests.
#
#   make vm-test                 both kernels, side by side (one verdict line each)
#   make vm-test KERNELS=6.12    one kernel
# It needs the host build (build/bin/zynqtag-planes) and, for the guest
# hooks of tests/vm/guest.d/, the armhf build (make armhf) and node-mavlink
# (make track-npm, the decoder of the track hook's messages).
.PHONY: vm-test

vm-test: kernel build armhf track-npm
	tests/vm/run.sh $(KERNELS)

# one kernel alone
vm-test-%:
	@$(MAKE) --no-print-directory vm-test KERNELS=$*

# one make test step for both kernels: they run side by side, and make
# test's summary shows each kernel's verdict line
TEST_STEPS += vm-test
