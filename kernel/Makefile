# SPDX-License-Identifier: GPL-2.0
# Out-of-tree build of zynqtag.ko:
#   make -C kernel KDIR=/path/to/linux-headers-or-tree [ARCH=arm CROSS_COMPILE=arm-linux-gnueabihf-]
#   make -C kernel stage     copy the shared headers in, for dkms (kernel/include/)
KDIR ?= /lib/modules/$(shell uname -r)/build
M := $(CURDIR)

all: modules

modules clean:
	$(MAKE) -C $(KDIR) M=$(M) $@

# dkms copies only kernel/: stage ../include/zynqtag into it first.
stage:
	mkdir -p include/zynqtag
	cp ../include/zynqtag/*.h include/zynqtag/

.PHONY: all modules clean stage
