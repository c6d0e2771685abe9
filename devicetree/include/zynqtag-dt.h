/* SPDX-License-Identifier: (GPL-2.0 OR MIT) */
/*
 * Device-tree constants used by zynqtag's .dts/.dtso sources, so that
 * `make dtbs` needs no kernel tree. Each value is device-tree ABI and equals
 * the kernel's include/dt-bindings/ header named beside it; `make dtbs-check`
 * compares them with Debian's linux-source. The #ifndef guards let a source
 * also include the kernel's own headers.
 */
#ifndef ZYNQTAG_DT_H
#define ZYNQTAG_DT_H

#ifndef GIC_SPI
#define GIC_SPI			0	/* interrupt-controller/arm-gic.h */
#endif
#ifndef IRQ_TYPE_LEVEL_HIGH
#define IRQ_TYPE_LEVEL_HIGH	4	/* interrupt-controller/irq.h */
#endif
#ifndef GPIO_ACTIVE_LOW
#define GPIO_ACTIVE_LOW		1	/* gpio/gpio.h */
#endif

#endif /* ZYNQTAG_DT_H */
