// SPDX-License-Identifier: GPL-2.0
/*
 * zynqtag: programming the core through its AXI-Lite registers.
 *
 * Only regmap accesses here, against the map in zynqtag/regs.h, so the
 * same code drives the FPGA core (MMIO regmap) and the model (regmap with
 * register callbacks). The core is a Vitis HLS block with ap_ctrl_hs: the
 * arguments are written, then ap_start; it raises ap_done and, with GIE
 * and IER set, its interrupt line until ISR is acknowledged.
 */

#include <linux/delay.h>
#include <linux/gpio/consumer.h>
#include <linux/regmap.h>

#include "zynqtag.h"

static void zt_hw_write(struct zt_dev *zt, unsigned int reg, u32 val)
{
	/* regmap's MMIO and callback buses cannot fail for in-range regs */
	regmap_write(zt->regmap, reg, val);
}

static u32 zt_hw_read(struct zt_dev *zt, unsigned int reg)
{
	unsigned int val = 0;

	regmap_read(zt->regmap, reg, &val);
	return val;
}

/* Enables the done interrupt and clears any status left from before. */
void zt_hw_init(struct zt_dev *zt)
{
	u32 isr = zt_hw_read(zt, ZT_REG_ISR);

	if (isr)
		zt_hw_write(zt, ZT_REG_ISR, isr);	/* toggle-on-write clears */
	zt_hw_write(zt, ZT_REG_IER, ZT_REG_IRQ_DONE);
	zt_hw_write(zt, ZT_REG_GIE, ZT_REG_GIE_ENABLE);
}

void zt_hw_start(struct zt_dev *zt, const struct zt_job *job)
{
	const struct zt_blur_coefs *k = &job->coefs;

	zt_hw_write(zt, ZT_REG_WIDTH, job->width);
	zt_hw_write(zt, ZT_REG_HEIGHT, job->height);
	zt_hw_write(zt, ZT_REG_SRC_STRIDE, job->src_stride);
	zt_hw_write(zt, ZT_REG_BLUR_STRIDE, job->blur_stride);
	zt_hw_write(zt, ZT_REG_MAG_STRIDE, job->mag_stride);
	zt_hw_write(zt, ZT_REG_THETA_STRIDE, job->theta_stride);
	zt_hw_write(zt, ZT_REG_COEF01,
		    k->c[0] | ((u32)k->c[1] << ZT_REG_COEF_HI_SHIFT));
	zt_hw_write(zt, ZT_REG_COEF23,
		    k->c[2] | ((u32)k->c[3] << ZT_REG_COEF_HI_SHIFT));
	zt_hw_write(zt, ZT_REG_PLANES, job->planes);
	zt_hw_write(zt, ZT_REG_SRC_ADDR, job->src_addr);
	zt_hw_write(zt, ZT_REG_BLUR_ADDR, job->blur_addr);
	zt_hw_write(zt, ZT_REG_MAG_ADDR, job->mag_addr);
	zt_hw_write(zt, ZT_REG_THETA_ADDR, job->theta_addr);
	/* the argument writes are posted before ap_start (same slave, in order) */
	zt_hw_write(zt, ZT_REG_CTRL, ZT_REG_CTRL_AP_START);
}

/* ISR bits that are both raised and enabled; 0 for a spurious interrupt. */
u32 zt_hw_irq_status(struct zt_dev *zt)
{
	return zt_hw_read(zt, ZT_REG_ISR) & ZT_REG_IRQ_DONE;
}

void zt_hw_irq_ack(struct zt_dev *zt, u32 status)
{
	zt_hw_write(zt, ZT_REG_ISR, status);
	/* ap_done is clear-on-read: consume it so the next job starts clean */
	zt_hw_read(zt, ZT_REG_CTRL);
}

/*
 * Brings a hung core back to idle. The HLS block has no soft reset in its
 * register map: only its ap_rst_n input, wired to the optional reset GPIO.
 * The model models that pin. Without either, nothing can reset the core;
 * the driver then only re-initialises the interrupt registers.
 */
void zt_hw_reset(struct zt_dev *zt)
{
	if (zt->reset_gpio) {
		gpiod_set_value_cansleep(zt->reset_gpio, 1);
		/* ap_rst_n must be held for a few ap_clk cycles; 1 us is ample */
		udelay(1);
		gpiod_set_value_cansleep(zt->reset_gpio, 0);
	}
	if (zt->model)
		zt_model_reset(zt->model);
	zt_hw_init(zt);
}

static const struct regmap_config zt_hw_regmap_config = {
	.name = "zynqtag",
	.reg_bits = 32,
	.val_bits = 32,
	.reg_stride = 4,
	.max_register = ZT_REG_SPAN - 4,
	/* accessed from the interrupt handler and from device_run */
	.fast_io = true,
};

struct regmap *zt_hw_regmap_mmio(struct zt_dev *zt, void __iomem *base)
{
	return devm_regmap_init_mmio(zt->dev, base, &zt_hw_regmap_config);
}
