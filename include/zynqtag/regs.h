/* SPDX-License-Identifier: (GPL-2.0 OR MIT) */
/*
 * zynqtag core register map: the AXI4-Lite control port of the HLS core.
 *
 * The HLS top (hls/zt_core.cpp) pins every argument to these offsets with
 * explicit s_axilite offset= pragmas; tests/hls/regmap_check verifies that
 * the two never disagree. The kernel driver and its hardware model include
 * this file. Layout follows Vitis HLS's ap_ctrl_hs block at 0x00..0x0c and
 * one 32-bit argument per 8 bytes from 0x10. The adapter decodes 8 address
 * bits: offsets in 0x00..0xff that name no register below read as 0.
 */
#ifndef ZYNQTAG_REGS_H
#define ZYNQTAG_REGS_H

/* Block-level handshake (ap_ctrl_hs) */
#define ZT_REG_CTRL			0x00
#define ZT_REG_CTRL_AP_START		(1u << 0)	/* W: start, self-clearing */
#define ZT_REG_CTRL_AP_DONE		(1u << 1)	/* R: clear on read */
#define ZT_REG_CTRL_AP_IDLE		(1u << 2)	/* R */
#define ZT_REG_CTRL_AP_READY		(1u << 3)	/* R */
#define ZT_REG_CTRL_AUTO_RESTART	(1u << 7)	/* RW, unused by zynqtag */
#define ZT_REG_GIE			0x04
#define ZT_REG_GIE_ENABLE		(1u << 0)
#define ZT_REG_IER			0x08
#define ZT_REG_ISR			0x0c	/* toggle on write 1 */
#define ZT_REG_IRQ_DONE			(1u << 0)	/* IER / ISR bit */
#define ZT_REG_IRQ_READY		(1u << 1)	/* IER / ISR bit */

/* Arguments of the top function */
#define ZT_REG_WIDTH			0x10	/* pixels, ZT_MIN_WIDTH..ZT_MAX_WIDTH */
#define ZT_REG_HEIGHT			0x18	/* lines */
#define ZT_REG_SRC_STRIDE		0x20	/* bytes, multiple of ZT_HW_ALIGN */
#define ZT_REG_BLUR_STRIDE		0x28
#define ZT_REG_MAG_STRIDE		0x30
#define ZT_REG_THETA_STRIDE		0x38
#define ZT_REG_COEF01			0x40	/* c[0] in 15:0, c[1] in 31:16 */
#define ZT_REG_COEF23			0x48	/* c[2] in 15:0, c[3] in 31:16 */
#define ZT_REG_COEF_LO_MASK		0x0000ffffu
#define ZT_REG_COEF_HI_SHIFT		16
#define ZT_REG_PLANES			0x50	/* which planes to write */
#define ZT_REG_PLANES_BLUR		(1u << 0)
#define ZT_REG_PLANES_MAG		(1u << 1)
#define ZT_REG_PLANES_THETA		(1u << 2)
#define ZT_REG_PLANES_ALL		0x7u
#define ZT_REG_SRC_ADDR			0x58	/* bus addresses, ZT_HW_ALIGN */
#define ZT_REG_BLUR_ADDR		0x60
#define ZT_REG_MAG_ADDR			0x68
#define ZT_REG_THETA_ADDR		0x70

/*
 * Identification: two read-only registers, the core's output arguments
 * `ident` and `version`. Vitis HLS gives an output scalar on s_axilite a data
 * register (read-only) and, 4 bytes above it, a control register whose bit 0
 * (ap_vld) is set when the core writes the value and cleared when it is read.
 * The core writes both at the start of every run, valid or refused; after a
 * reset of the PL the data registers read 0 until the first run. So a driver
 * reads IDENT; if it reads 0, it starts one refused run (all arguments 0:
 * width 0 is refused, no memory is touched, ap_done follows within a few
 * clocks) and reads IDENT and VERSION again.
 */
#define ZT_REG_IDENT			0x78	/* R: ZT_IDENT_VALUE */
#define ZT_REG_IDENT_CTRL		0x7c	/* R/COR: ZT_REG_OUT_VLD */
#define ZT_REG_VERSION			0x80	/* R: ZT_VERSION_VALUE */
#define ZT_REG_VERSION_CTRL		0x84	/* R/COR: ZT_REG_OUT_VLD */
#define ZT_REG_OUT_VLD			(1u << 0)	/* ap_vld of an output */
#define ZT_REG_SPAN			0x88	/* end of the last register */

/* "ZTAG" in ASCII, 'Z' in the most significant byte */
#define ZT_IDENT_VALUE			0x5a544147u
/*
 * VERSION: major in 31:16 (a change the driver must know: registers moved or
 * their meaning changed), minor in 15:0 (compatible additions).
 */
#define ZT_VERSION_MAJOR_SHIFT		16
#define ZT_VERSION_MAJOR_MASK		0xffff0000u
#define ZT_VERSION_MINOR_SHIFT		0
#define ZT_VERSION_MINOR_MASK		0x0000ffffu
#define ZT_VERSION_MAJOR		1u
#define ZT_VERSION_MINOR		0u
#define ZT_VERSION_VALUE		\
	((ZT_VERSION_MAJOR << ZT_VERSION_MAJOR_SHIFT) | \
	 (ZT_VERSION_MINOR << ZT_VERSION_MINOR_SHIFT))
#define ZT_VERSION_GET_MAJOR(v)		\
	(((v) & ZT_VERSION_MAJOR_MASK) >> ZT_VERSION_MAJOR_SHIFT)
#define ZT_VERSION_GET_MINOR(v)		\
	(((v) & ZT_VERSION_MINOR_MASK) >> ZT_VERSION_MINOR_SHIFT)

/*
 * The AXI4 masters move 64-bit beats: plane addresses and strides must be
 * multiples of 8 bytes, and each stride must hold the line rounded up to
 * whole beats, because the core writes whole beats.
 */
#define ZT_HW_BEAT_BYTES		8
#define ZT_HW_ALIGN			ZT_HW_BEAT_BYTES

#endif /* ZYNQTAG_REGS_H */
