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

.PHONY: kernel kernel-fetch kernel-check kernel-build-one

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
	  if grep -E 'warning:|error:' $$out/build.log; then echo "kernel: $$ZT_KVER: warnings" >&2; exit 1; fi

# checkpatch.pl from Debian's linux-source tarball (extracted once into build/),
# then sparse on a full rebuild against each kernel.
KERNEL_SRC_TAR := $(firstword $(wildcard /usr/src/linux-source-*.tar.xz))
CHECKPATCH_DIR := build/checkpatch

$(CHECKPATCH_DIR)/.stamp:
	@test -n "$(KERNEL_SRC_TAR)" || { echo "kernel-check: no /usr/src/linux-source-*.tar.xz (make setup)" >&2; exit 1; }
	mkdir -p $(CHECKPATCH_DIR)
	tar -xf $(KERNEL_SRC_TAR) -C $(CHECKPATCH_DIR) --strip-components=1 --wildcards \
	  '*/scripts/checkpatch.pl' '*/scripts/spelling.txt' '*/scripts/const_structs.checkpatch'
	touch $@

# zynqtag-compat.h is the one place that compares LINUX_VERSION_CODE, which
# checkpatch flags (LINUX_VERSION_CODE, CONSTANT_COMPARISON) because in-tree
# code has no use for it; an out-of-tree module built for 6.1 and 6.12 must.
# Those two types are ignored for that file only; everything else is --strict.
CHECKPATCH := $(CHECKPATCH_DIR)/scripts/checkpatch.pl --strict --no-tree --terse --show-types \
              --ignore SPDX_LICENSE_TAG,FILE_PATH_CHANGES
kernel-check: $(CHECKPATCH_DIR)/.stamp kernel-fetch
	@set -e; echo "kernel-check: checkpatch --strict"; \
	  { $(CHECKPATCH) -f $(filter-out kernel/zynqtag-compat.h,$(wildcard kernel/*.c kernel/*.h)) || true; \
	    $(CHECKPATCH) --ignore LINUX_VERSION_CODE,CONSTANT_COMPARISON -f kernel/zynqtag-compat.h || true; \
	  } | tee build/checkpatch/report.txt; \
	  if grep -qE ': (ERROR|WARNING|CHECK):' build/checkpatch/report.txt; then \
	    echo "kernel-check: checkpatch found problems" >&2; exit 1; fi
	@set -e; for k in $(KERNELS); do \
	  rm -f build/kernel/$$k/*.o; \
	  $(MAKE) --no-print-directory kernel-build-one KSERIES=$$k KBUILD_EXTRA=C=1; done
	@echo "kernel-check: checkpatch and sparse clean for $(KERNELS)"

TEST_PREREQS += kernel-check
