# Kernel module: zynqtag.ko cross-built against Debian's armhf 6.1 and 6.12
# kernels (headers fetched by tests/vm/fetch.sh into build/vm/<series>/), and
# its checks.
#
#   make kernel                    build for every kernel in KERNELS
#   make kernel KERNELS=6.12       one kernel
#   make kernel-check              checkpatch.pl --strict + sparse (C=1): no errors, no warnings
#
# Each kernel builds in its own folder build/kernel/<series>/, which links
# kernel/'s sources and the shared include/ (so the two builds never mix).

KERNELS       ?= 6.1 6.12
KERNEL_SRCS   := $(wildcard kernel/*.c kernel/*.h) kernel/Kbuild kernel/uapi/linux/zynqtag.h \
                 include/zynqtag/pixel.h include/zynqtag/regs.h
KERNEL_CROSS  ?= arm-linux-gnueabihf-
KERNEL_JOBS   ?= 2

.PHONY: kernel kernel-fetch kernel-check kernel-build-one kernel-loopback-one

kernel-fetch:
	tests/vm/fetch.sh $(KERNELS)

kernel: kernel-fetch
	@set -e; for k in $(KERNELS); do $(MAKE) --no-print-directory kernel-build-one KSERIES=$$k; done

# One kernel: KSERIES=6.1|6.12; extra kbuild flags in KBUILD_EXTRA (C=1 for sparse).
kernel-build-one:
	@set -e; . build/vm/$(KSERIES)/env.sh; \
	  kdir=$(CURDIR)/build/vm/$(KSERIES)/root/usr/src/$$ZT_HEADERS; \
	  out=$(CURDIR)/build/kernel/$(KSERIES); mkdir -p $$out; \
	  for f in $(notdir $(wildcard kernel/*.c kernel/*.h)) Kbuild; do ln -sfn $(CURDIR)/kernel/$$f $$out/$$f; done; \
	  ln -sfn $(CURDIR)/kernel/uapi $$out/uapi; ln -sfn $(CURDIR)/include $$out/include; \
	  echo "kernel: building zynqtag.ko for $$ZT_KVER"; \
	  $(MAKE) --no-print-directory -C $$kdir M=$$out ARCH=arm CROSS_COMPILE=$(KERNEL_CROSS) \
	    W=1 -j$(KERNEL_JOBS) $(KBUILD_EXTRA) modules >$$out/build.log 2>&1 || { cat $$out/build.log; exit 1; }; \
	  cat $$out/build.log; \
	  if grep -E 'warning:|error:' $$out/build.log; then echo "kernel: $$ZT_KVER: warnings" >&2; exit 1; fi; \
	  $(MAKE) --no-print-directory kernel-loopback-one KSERIES=$(KSERIES) KDIR=$$kdir

# v4l2loopback (the VM bench's MJPEG camera, tests/vm/guest.d/mjpeg.sh) from the
# pinned DKMS source that tests/vm/fetch.sh unpacked, built as DKMS would, into
# build/kernel/<series>/v4l2loopback/ (not ours: its warnings are not checked,
# and kernel-check leaves it out)
LOOPBACK_SRC = $(wildcard $(CURDIR)/build/vm/loopback/root/usr/src/v4l2loopback-*)
kernel-loopback-one:
	@set -e; src="$(LOOPBACK_SRC)"; \
	  test -n "$$src" || { echo "kernel: no v4l2loopback source in build/vm/loopback (tests/vm/fetch.sh)" >&2; exit 1; }; \
	  out=$(CURDIR)/build/kernel/$(KSERIES)/v4l2loopback; mkdir -p $$out; \
	  for f in $$src/Kbuild $$src/*.c $$src/*.h; do ln -sfn $$f $$out/$${f##*/}; done; \
	  echo "kernel: building v4l2loopback.ko ($${src##*/}) for $(KSERIES)"; \
	  $(MAKE) --no-print-directory -C $(KDIR) M=$$out ARCH=arm CROSS_COMPILE=$(KERNEL_CROSS) \
	    -j$(KERNEL_JOBS) modules >$$out/build.log 2>&1 || { cat $$out/build.log; exit 1; }

# checkpatch.pl from Debian's linux-source tarball (extracted once into build/),
# then sparse on a full rebuild against each kernel. The tarball is looked up
# when the recipe runs: make caches directory listings, and set-up may have
# installed it after this makefile was read.
CHECKPATCH_DIR := build/checkpatch

$(CHECKPATCH_DIR)/.stamp:
	@tar=$$(ls /usr/src/linux-source-*.tar.xz 2>/dev/null | sort -V | tail -n 1); \
	  test -n "$$tar" || { echo "kernel-check: no /usr/src/linux-source-*.tar.xz (make setup)" >&2; exit 1; }; \
	  mkdir -p $(CHECKPATCH_DIR); echo "kernel-check: extracting checkpatch.pl from $$tar"; \
	  tar -xf $$tar -C $(CHECKPATCH_DIR) --strip-components=1 --wildcards \
	    '*/scripts/checkpatch.pl' '*/scripts/spelling.txt' '*/scripts/const_structs.checkpatch'
	touch $@

# zynqtag-compat.h is the one place that compares LINUX_VERSION_CODE, which
# checkpatch flags (LINUX_VERSION_CODE, CONSTANT_COMPARISON) because in-tree
# code has no use for it; an out-of-tree module built for 6.1 and 6.12 must.
# Those two types are ignored for that file only; everything else is --strict.
# Each file must end in checkpatch's own "total: 0 errors, 0 warnings, 0 checks"
# line: a checkpatch that crashes, or never reaches a file, prints none.
CHECKPATCH := $(CHECKPATCH_DIR)/scripts/checkpatch.pl --strict --no-tree --show-types \
              --ignore SPDX_LICENSE_TAG,FILE_PATH_CHANGES
CHECKPATCH_FILES = $(sort $(wildcard kernel/*.c kernel/*.h) kernel/uapi/linux/zynqtag.h)
kernel-check: $(CHECKPATCH_DIR)/.stamp kernel-fetch
	@echo "kernel-check: checkpatch --strict"; bad=0; n=0; \
	  for f in $(CHECKPATCH_FILES); do \
	    extra=; [ $$f = kernel/zynqtag-compat.h ] && extra="--ignore LINUX_VERSION_CODE,CONSTANT_COMPARISON"; \
	    out=$$($(CHECKPATCH) $$extra -f $$f 2>&1); rc=$$?; n=$$((n + 1)); \
	    if [ $$rc -ne 0 ] || ! grep -q '^total: 0 errors, 0 warnings, 0 checks, ' <<<"$$out"; then \
	      echo "$$out" | grep -vE '^(-+|NOTE: .*)$$'; echo "kernel-check: $$f: not clean (checkpatch exit $$rc)" >&2; bad=1; \
	    else echo "  $$f: $$(grep '^total:' <<<"$$out")"; fi; \
	  done; [ $$bad -eq 0 ] || exit 1; echo "kernel-check: checkpatch clean, $$n files"
	@set -e; for k in $(KERNELS); do \
	  rm -f build/kernel/$$k/*.o; \
	  $(MAKE) --no-print-directory kernel-build-one KSERIES=$$k KBUILD_EXTRA=C=1; done
	@echo "kernel-check: checkpatch and sparse clean for $(KERNELS)"

TEST_STEPS += kernel-check
