// SPDX-License-Identifier: GPL-2.0
/*
 * zynqtag: programming the core through its AXI-Lite registers.
 *
 * Only regmap accesses here, against the map in zynqtag/regs.h, so the
 * same code drives the FPGA core (MMIO regmap) and the model (regmap with
 * register callbacks, same register table). The core is a Vitis HLS block
 * with ap_ctrl_hs: the arguments are written, then ap_start; it raises
 * ap_done and, with GIE and IER set, its interrupt line until ISR is
 * acknowledged. ap_start written while the core is busy is latched and
 * starts the next run as soon as the current one ends, with whatever the
 * argument registers hold then: so a job is only ever started on an idle
 * core (zt_hw_idle_atomic()), and a core that does not go idle after a
 * timeout is never given another job.
 */

#include <linux/delay.h>
#include <linux/gpio/consumer.h>
#include <linux/regmap.h>

#include "zynqtag.h"

/*
 * Reset timing. The block design routes the reset GPIO into a
 * proc_sys_reset (PG164) clocked by FCLK0: its aux_reset_in must stay
 * asserted for C_AUX_RST_WIDTH (4) slowest_sync_clk cycles to pass the
 * input filter, and after release it holds interconnect_aresetn for 16
 * cycles and peripheral_aresetn (the core's ap_rst_n) for 16 more. At the
 * slowest FCLK0 the driver accepts (10 MHz), 4 cycles are 0.4 us and
 * 4 + 32 cycles 3.6 us; the delays below leave a margin for the EMIO
 * GPIO path. After that the HLS block comes out of reset idle within a
 * few cycles, which zt_hw_reset() checks before IER/GIE are programmed.
 */
#define ZT_RESET_ASSERT_US	10
#define ZT_RESET_RELEASE_US	20
#define ZT_RESET_IDLE_MS	1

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

/*
 * Whether the core is idle, from any context: a few reads over at most
 * 20 us (ap_idle follows ap_done by a cycle). Reading CTRL consumes a
 * pending ap_done, which the interrupt handler has already seen.
 */
bool zt_hw_idle_atomic(struct zt_dev *zt)
{
	unsigned int val;

	return !regmap_read_poll_timeout_atomic(zt->regmap, ZT_REG_CTRL, val,
						val & ZT_REG_CTRL_AP_IDLE, 2,
						20);
}

/* Waits, sleeping, up to timeout_ms for the core to be idle. */
bool zt_hw_wait_idle(struct zt_dev *zt, unsigned int timeout_ms)
{
	unsigned int val;

	return !regmap_read_poll_timeout(zt->regmap, ZT_REG_CTRL, val,
					 val & ZT_REG_CTRL_AP_IDLE, 200,
					 timeout_ms * USEC_PER_MSEC);
}

/* Called with the core idle (checked by the caller). */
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
 * Pulses the core's reset and brings its interrupt registers back: the
 * HLS block has no soft reset in its register map, only its ap_rst_n
 * input, wired to the reset GPIO. Without the GPIO nothing can reset the
 * core, and this only waits for it to be idle. The model's reset is that
 * pin too: it is reset only when the node has a reset line.
 *
 * Returns 0 with the core idle and IER/GIE programmed, -EBUSY if it is
 * still busy (hung, or finishing a job, with no reset line). Sleeps.
 */
int zt_hw_reset(struct zt_dev *zt)
{
	if (zt->reset_gpio) {
		gpiod_set_value_cansleep(zt->reset_gpio, 1);
		fsleep(ZT_RESET_ASSERT_US);
		if (zt->model)
			zt_model_reset(zt->model);
		gpiod_set_value_cansleep(zt->reset_gpio, 0);
		fsleep(ZT_RESET_RELEASE_US);
		atomic_inc(&zt->stats.resets);
	}
	if (!zt_hw_wait_idle(zt, ZT_RESET_IDLE_MS))
		return -EBUSY;
	zt_hw_init(zt);
	return 0;
}

/*
 * Identifies the core (with its clock running and the core idle): IDENT
 * and VERSION are output arguments of the HLS top, written by every run
 * and 0 after a reset until the first (regs.h). If IDENT reads 0, one
 * refused run (width 0: no memory is touched, ap_done within a few
 * cycles) makes the core write them; interrupts are off (IER/GIE are
 * programmed after this). A different IDENT is not a zynqtag core; a
 * different major version has a register map this driver does not know.
 */
int zt_hw_check_ident(struct zt_dev *zt)
{
	if (!zt_hw_read(zt, ZT_REG_IDENT)) {
		zt_hw_write(zt, ZT_REG_IER, 0);
		zt_hw_write(zt, ZT_REG_GIE, 0);
		zt_hw_write(zt, ZT_REG_WIDTH, 0);
		zt_hw_write(zt, ZT_REG_HEIGHT, 0);
		zt_hw_write(zt, ZT_REG_CTRL, ZT_REG_CTRL_AP_START);
		/* the core takes cycles; the model a work item: base budget */
		if (!zt_hw_wait_idle(zt, zt->variant->timeout_base_ms))
			return dev_err_probe(zt->dev, -EIO,
					     "core did not finish its identification run\n");
	}
	zt->ident = zt_hw_read(zt, ZT_REG_IDENT);
	zt->version = zt_hw_read(zt, ZT_REG_VERSION);
	/* clear-on-read valid flags of the two outputs */
	zt_hw_read(zt, ZT_REG_IDENT_CTRL);
	zt_hw_read(zt, ZT_REG_VERSION_CTRL);
	if (zt->ident != ZT_IDENT_VALUE)
		return dev_err_probe(zt->dev, -ENODEV,
				     "IDENT %#010x is not a zynqtag core (want %#010x): wrong bitstream?\n",
				     zt->ident, ZT_IDENT_VALUE);
	if (ZT_VERSION_GET_MAJOR(zt->version) != ZT_VERSION_MAJOR)
		return dev_err_probe(zt->dev, -ENODEV,
				     "core version %u.%u, this driver knows %u.x\n",
				     ZT_VERSION_GET_MAJOR(zt->version),
				     ZT_VERSION_GET_MINOR(zt->version),
				     ZT_VERSION_MAJOR);
	return 0;
}

/*
 * The register table, shared by the MMIO regmap and the model's: every
 * register of regs.h is readable, the holes between them are not (regmap
 * refuses them, and its debugfs dump skips them), IDENT/VERSION and
 * their flags cannot be written, and the registers with read side
 * effects (CTRL: ap_done clear-on-read; ISR; the ap_vld flags) are
 * precious, so only the driver's own code reads them. Nothing is cached.
 */
static bool zt_hw_reg_is_arg(unsigned int reg)
{
	return reg >= ZT_REG_WIDTH && reg <= ZT_REG_THETA_ADDR &&
	       !((reg - ZT_REG_WIDTH) % 8);
}

static bool zt_hw_reg_is_ident(unsigned int reg)
{
	return reg == ZT_REG_IDENT || reg == ZT_REG_IDENT_CTRL ||
	       reg == ZT_REG_VERSION || reg == ZT_REG_VERSION_CTRL;
}

static bool zt_hw_readable(struct device *dev, unsigned int reg)
{
	return reg <= ZT_REG_ISR || zt_hw_reg_is_arg(reg) ||
	       zt_hw_reg_is_ident(reg);
}

static bool zt_hw_writeable(struct device *dev, unsigned int reg)
{
	return reg <= ZT_REG_ISR || zt_hw_reg_is_arg(reg);
}

static bool zt_hw_precious(struct device *dev, unsigned int reg)
{
	return reg == ZT_REG_CTRL || reg == ZT_REG_ISR ||
	       reg == ZT_REG_IDENT_CTRL || reg == ZT_REG_VERSION_CTRL;
}

static bool zt_hw_volatile(struct device *dev, unsigned int reg)
{
	return true;
}

const struct regmap_config zt_hw_regmap_config = {
	.name = "zynqtag",
	.reg_bits = 32,
	.val_bits = 32,
	.reg_stride = 4,
	.max_register = ZT_REG_SPAN - 4,
	.readable_reg = zt_hw_readable,
	.writeable_reg = zt_hw_writeable,
	.precious_reg = zt_hw_precious,
	.volatile_reg = zt_hw_volatile,
	.cache_type = REGCACHE_NONE,
	/* accessed from the interrupt handler and from device_run */
	.fast_io = true,
};

/*
 * The MMIO regmap enables ap_clk around every access (clk_enable: atomic,
 * the clock stays prepared), so no access, not even regmap's debugfs,
 * reaches the AXI-Lite port with the clock off, which would hang the bus.
 */
struct regmap *zt_hw_regmap_mmio(struct zt_dev *zt, void __iomem *base)
{
	return devm_regmap_init_mmio_clk(zt->dev, "ap_clk", base,
					 &zt_hw_regmap_config);
}
