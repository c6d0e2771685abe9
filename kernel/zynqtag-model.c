// SPDX-License-Identifier: GPL-2.0
/*
 * zynqtag: a register-level model of the FPGA core ("zynqtag,model").
 *
 * The model sits behind a regmap whose reg_read/reg_write callbacks land
 * here, so everything above regmap is the same code for the model and for
 * the real core. It knows only what the driver writes into the registers
 * (sizes, strides, coefficients, plane mask, bus addresses, ap_start) and
 * answers as the Vitis HLS ap_ctrl_hs block does: ap_start/ap_idle/ap_ready
 * and clear-on-read ap_done in CTRL, GIE/IER, toggle-on-write ISR, and a
 * level interrupt while GIE && (ISR & IER). As on the silicon, ap_start
 * written while a run is in progress is latched (CTRL reads it back) and
 * starts the next run when the current one ends, with the argument
 * registers as they are then; and the output registers IDENT and VERSION
 * read 0 after a reset until a run (even a refused one) has written them,
 * each with a clear-on-read ap_vld flag.
 *
 * Memory: the core's AXI master reads and writes the frames by bus
 * address. The model does the same through the CPU: it turns the bus
 * address back into a physical one (dma_to_phys) and maps it with
 * memremap(MEMREMAP_WB). That reaches the buffers because vb2-dma-contig
 * hands out physically contiguous memory (CMA) and imports only
 * contiguous DMABUFs, and because, with no IOMMU, the bus address the
 * driver programs is a physical address. The model is meant for QEMU,
 * whose CPUs model no caches, so the cacheable alias it uses and the
 * driver's (possibly uncached) mapping of the same pages see the same
 * bytes; it is never bound on real silicon.
 *
 * Interrupt: the model sets the device's interrupt line pending in the
 * interrupt controller (irq_set_irqchip_state), so the interrupt is
 * delivered through the real controller to the handler the driver
 * requested from its "interrupts" property, exactly as the core's IRQ_F2P
 * line would be. The bench's node uses a GIC SPI that nothing else drives.
 *
 * Reset: the core has no reset register, only its ap_rst_n pin (the
 * reset GPIO); zt_model_reset() models that pin, and the driver calls it
 * only while it drives the GPIO. A node without reset-gpios has no way to
 * reset the model either: a job still running after a timeout goes on,
 * and its late completion arrives after the watchdog, as on the silicon.
 *
 * Frames are computed on an ordered workqueue with include/zynqtag/pixel.h,
 * the arithmetic the HLS core and the library's CPU backend share.
 *
 * debugfs fault knobs (in the device's debugfs folder):
 *   never_finish    number of coming jobs the model accepts and never ends
 *   finish_late_ms  delay before each job's completion, milliseconds
 *   spurious_irq    writing raises the interrupt with no status bit set
 */

#include <linux/debugfs.h>
#include <linux/device.h>
#include <linux/dma-direct.h>
#include <linux/interrupt.h>
#include <linux/io.h>
#include <linux/irq.h>
#include <linux/regmap.h>
#include <linux/slab.h>

#include "zynqtag.h"

#define ZT_MODEL_NREGS		(ZT_REG_SPAN / 4)
#define ZT_MODEL_ROWS		3	/* blurred rows y-1, y, y+1 */

struct zt_model {
	struct zt_dev *zt;

	/* lock protects regs, busy, start_pending, done_latched, gen and job */
	spinlock_t lock;
	u32 regs[ZT_MODEL_NREGS];
	bool busy;			/* a run in progress */
	bool start_pending;		/* ap_start latched while busy */
	bool done_latched;		/* CTRL.ap_done, clear on read */
	u32 gen;			/* bumped by reset: drops a job in flight */
	struct zt_job job;		/* arguments latched at ap_start */

	struct workqueue_struct *wq;
	struct delayed_work work;

	/* fault knobs (debugfs) */
	u32 never_finish;
	u32 finish_late_ms;

	/* line buffers, used only by the work item */
	s16 *vsum;			/* vertical pass, Q8.6, one line */
	u16 *brow[ZT_MODEL_ROWS];	/* blurred B, Q8.4, one line each */
	s32 brow_y[ZT_MODEL_ROWS];
};

/* ------------------------------------------------------------------ */
/* The pixel pipeline, on frames reached through their bus addresses  */
/* ------------------------------------------------------------------ */

/* B of line y (Q8.4): vertical 7-tap pass, then horizontal. */
static void zt_model_blur_line(struct zt_model *m, const u8 *src,
			       const struct zt_job *job, s32 y, u16 *out)
{
	s32 w = job->width, h = job->height;
	s16 t[ZT_BLUR_TAPS];
	s32 x, i;

	for (x = 0; x < w; x++) {
		for (i = 0; i < ZT_BLUR_TAPS; i++) {
			s32 yy = zt_clamp_coord(y - ZT_BLUR_RADIUS + i, h);

			t[i] = zt_blur_pixel(src[(size_t)yy * job->src_stride + x]);
		}
		m->vsum[x] = zt_blur_tap7(t, &job->coefs);
	}
	for (x = 0; x < w; x++) {
		for (i = 0; i < ZT_BLUR_TAPS; i++)
			t[i] = m->vsum[zt_clamp_coord(x - ZT_BLUR_RADIUS + i, w)];
		out[x] = zt_blur_finish(zt_blur_tap7(t, &job->coefs));
	}
}

/* Blurred line y from a three-line cache: lines y-1, y, y+1 share it. */
static const u16 *zt_model_line(struct zt_model *m, const u8 *src,
				const struct zt_job *job, s32 y)
{
	int slot = y % ZT_MODEL_ROWS;

	if (m->brow_y[slot] != y) {
		zt_model_blur_line(m, src, job, y, m->brow[slot]);
		m->brow_y[slot] = y;
	}
	return m->brow[slot];
}

/* Zeroes the bytes between the end of a line and its last 8-byte beat. */
static void zt_model_pad(u8 *line, size_t bytes)
{
	size_t end = ALIGN(bytes, ZT_HW_BEAT_BYTES);

	memset(line + bytes, 0, end - bytes);
}

static void zt_model_compute(struct zt_model *m, const struct zt_job *job,
			     const u8 *src, u8 *blur, u8 *mag, u8 *theta)
{
	s32 w = job->width, h = job->height;
	s32 x, y;
	int i;

	for (i = 0; i < ZT_MODEL_ROWS; i++)
		m->brow_y[i] = -1;

	for (y = 0; y < h; y++) {
		const u16 *prev = zt_model_line(m, src, job,
						zt_clamp_coord(y - 1, h));
		const u16 *next = zt_model_line(m, src, job,
						zt_clamp_coord(y + 1, h));
		const u16 *cur = zt_model_line(m, src, job, y);
		u8 *bl = blur ? blur + (size_t)y * job->blur_stride : NULL;
		u8 *ml = mag ? mag + (size_t)y * job->mag_stride : NULL;
		u8 *tl = theta ? theta + (size_t)y * job->theta_stride : NULL;

		for (x = 0; x < w; x++) {
			s16 gx = zt_gradient(cur[zt_clamp_coord(x + 1, w)],
					     cur[zt_clamp_coord(x - 1, w)]);
			s16 gy = zt_gradient(next[x], prev[x]);
			u16 mg, th;

			zt_polar(gx, gy, &mg, &th);
			if (bl)
				bl[x] = zt_blur_to_u8(cur[x]);
			if (ml)
				put_unaligned_le16(mg, ml + 2 * x);
			if (tl)
				put_unaligned_le16(th, tl + 2 * x);
		}
		if (bl)
			zt_model_pad(bl, w);
		if (ml)
			zt_model_pad(ml, 2 * w);
		if (tl)
			zt_model_pad(tl, 2 * w);
		cond_resched();
	}
}

/* ------------------------------------------------------------------ */
/* The AXI master: bus addresses to memory                             */
/* ------------------------------------------------------------------ */

static void *zt_model_map(struct zt_model *m, u32 addr, size_t size)
{
	struct device *dev = m->zt->dev;
	phys_addr_t phys = dma_to_phys(dev, addr);
	void *p;

	if (!addr || !IS_ALIGNED(addr, ZT_HW_ALIGN)) {
		dev_err_ratelimited(dev, "model: bad bus address %#x\n", addr);
		return NULL;
	}
	p = memremap(phys, size, MEMREMAP_WB);
	if (!p)
		dev_err_ratelimited(dev, "model: bus error at %#x (+%zu)\n",
				    addr, size);
	return p;
}

/*
 * The core's acceptance rule (zt_core_args_valid() of hls/zt_core.hpp):
 * sizes within the line buffers, the source stride and each enabled
 * plane's stride a multiple of 8 holding a line rounded up to beats, a
 * coefficient set pixel.h accepts. Plane bits above ZT_REG_PLANES_ALL are ignored.
 */
static bool zt_model_stride_ok(u32 stride, u32 width, u32 bpp)
{
	return IS_ALIGNED(stride, ZT_HW_ALIGN) &&
	       stride >= ALIGN(width * bpp, ZT_HW_BEAT_BYTES);
}

static bool zt_model_job_valid(const struct zt_job *job)
{
	u32 w = job->width;

	if (w < ZT_MIN_WIDTH || w > ZT_MAX_WIDTH ||
	    job->height < ZT_MIN_HEIGHT || job->height > ZT_MAX_HEIGHT)
		return false;
	if (!zt_model_stride_ok(job->src_stride, w, 1))
		return false;
	if ((job->planes & ZT_REG_PLANES_BLUR) &&
	    !zt_model_stride_ok(job->blur_stride, w, 1))
		return false;
	if ((job->planes & ZT_REG_PLANES_MAG) &&
	    !zt_model_stride_ok(job->mag_stride, w, 2))
		return false;
	if ((job->planes & ZT_REG_PLANES_THETA) &&
	    !zt_model_stride_ok(job->theta_stride, w, 2))
		return false;
	return zt_blur_coefs_valid(&job->coefs);
}

/*
 * Runs one job. Invalid arguments: like the core, touch no memory and
 * finish at once (true). A bus error (an address that is not RAM) hangs
 * the core: false, the job never finishes.
 */
static bool zt_model_run(struct zt_model *m, const struct zt_job *job)
{
	size_t h = job->height;
	void *src, *blur = NULL, *mag = NULL, *theta = NULL;
	bool ok = false;

	if (!zt_model_job_valid(job)) {
		dev_dbg(m->zt->dev, "model: refused %ux%u planes %#x\n",
			job->width, job->height, job->planes);
		return true;
	}
	src = zt_model_map(m, job->src_addr, job->src_stride * h);
	if (!src)
		return false;
	if (job->planes & ZT_REG_PLANES_BLUR) {
		blur = zt_model_map(m, job->blur_addr, job->blur_stride * h);
		if (!blur)
			goto out;
	}
	if (job->planes & ZT_REG_PLANES_MAG) {
		mag = zt_model_map(m, job->mag_addr, job->mag_stride * h);
		if (!mag)
			goto out;
	}
	if (job->planes & ZT_REG_PLANES_THETA) {
		theta = zt_model_map(m, job->theta_addr, job->theta_stride * h);
		if (!theta)
			goto out;
	}
	zt_model_compute(m, job, src, blur, mag, theta);
	ok = true;
out:
	if (theta)
		memunmap(theta);
	if (mag)
		memunmap(mag);
	if (blur)
		memunmap(blur);
	memunmap(src);
	return ok;
}

/* ------------------------------------------------------------------ */
/* Control block and interrupt                                         */
/* ------------------------------------------------------------------ */

static void zt_model_raise_irq(struct zt_model *m)
{
	int ret = irq_set_irqchip_state(m->zt->irq, IRQCHIP_STATE_PENDING,
					true);

	if (ret)
		dev_err_ratelimited(m->zt->dev,
				    "model: cannot raise irq %d: %d\n",
				    m->zt->irq, ret);
}

/* The interrupt output of the HLS block; called with lock held. */
static bool zt_model_irq_line(struct zt_model *m)
{
	return (m->regs[ZT_REG_GIE / 4] & ZT_REG_GIE_ENABLE) &&
	       (m->regs[ZT_REG_ISR / 4] & m->regs[ZT_REG_IER / 4]);
}

static void zt_model_start(struct zt_model *m);

static void zt_model_work(struct work_struct *work)
{
	struct zt_model *m = container_of(to_delayed_work(work),
					  struct zt_model, work);
	struct zt_job job;
	bool ok, raise = false;
	u32 gen;

	spin_lock_irq(&m->lock);
	job = m->job;
	gen = m->gen;
	spin_unlock_irq(&m->lock);

	ok = zt_model_run(m, &job);

	spin_lock_irq(&m->lock);
	/* a reset in between dropped this job; a hung job never finishes */
	if (ok && gen == m->gen && m->busy) {
		m->busy = false;
		m->done_latched = true;
		/* HLS sets an ISR bit only for an enabled event */
		m->regs[ZT_REG_ISR / 4] |= m->regs[ZT_REG_IER / 4] &
					   ZT_REG_IRQ_DONE;
		raise = zt_model_irq_line(m);
		/* an ap_start latched during the run starts the next one */
		if (m->start_pending) {
			m->start_pending = false;
			zt_model_start(m);
		}
	}
	spin_unlock_irq(&m->lock);

	if (raise)
		zt_model_raise_irq(m);
}

/* ap_start: latch the arguments, as the core does; called with lock held */
static void zt_model_start(struct zt_model *m)
{
	const u32 *r = m->regs;
	struct zt_job *job = &m->job;

	job->width = r[ZT_REG_WIDTH / 4];
	job->height = r[ZT_REG_HEIGHT / 4];
	job->src_stride = r[ZT_REG_SRC_STRIDE / 4];
	job->blur_stride = r[ZT_REG_BLUR_STRIDE / 4];
	job->mag_stride = r[ZT_REG_MAG_STRIDE / 4];
	job->theta_stride = r[ZT_REG_THETA_STRIDE / 4];
	job->coefs.c[0] = r[ZT_REG_COEF01 / 4] & ZT_REG_COEF_LO_MASK;
	job->coefs.c[1] = r[ZT_REG_COEF01 / 4] >> ZT_REG_COEF_HI_SHIFT;
	job->coefs.c[2] = r[ZT_REG_COEF23 / 4] & ZT_REG_COEF_LO_MASK;
	job->coefs.c[3] = r[ZT_REG_COEF23 / 4] >> ZT_REG_COEF_HI_SHIFT;
	job->planes = r[ZT_REG_PLANES / 4];
	job->src_addr = r[ZT_REG_SRC_ADDR / 4];
	job->blur_addr = r[ZT_REG_BLUR_ADDR / 4];
	job->mag_addr = r[ZT_REG_MAG_ADDR / 4];
	job->theta_addr = r[ZT_REG_THETA_ADDR / 4];

	/* the output arguments, written by every run */
	m->regs[ZT_REG_IDENT / 4] = ZT_IDENT_VALUE;
	m->regs[ZT_REG_IDENT_CTRL / 4] = ZT_REG_OUT_VLD;
	m->regs[ZT_REG_VERSION / 4] = ZT_VERSION_VALUE;
	m->regs[ZT_REG_VERSION_CTRL / 4] = ZT_REG_OUT_VLD;

	m->busy = true;
	if (m->never_finish) {
		m->never_finish--;
		return;		/* stays busy until reset */
	}
	queue_delayed_work(m->wq, &m->work,
			   msecs_to_jiffies(m->finish_late_ms));
}

static int zt_model_reg_read(void *context, unsigned int reg,
			     unsigned int *val)
{
	struct zt_model *m = context;
	unsigned long flags;

	if (reg >= ZT_REG_SPAN || reg % 4)
		return -EINVAL;
	spin_lock_irqsave(&m->lock, flags);
	switch (reg) {
	case ZT_REG_CTRL:
		*val = m->regs[0] & ZT_REG_CTRL_AUTO_RESTART;
		if (m->start_pending)
			*val |= ZT_REG_CTRL_AP_START;
		if (!m->busy)
			*val |= ZT_REG_CTRL_AP_IDLE | ZT_REG_CTRL_AP_READY;
		if (m->done_latched)
			*val |= ZT_REG_CTRL_AP_DONE;
		m->done_latched = false;
		break;
	case ZT_REG_IDENT_CTRL:
	case ZT_REG_VERSION_CTRL:
		*val = m->regs[reg / 4];
		m->regs[reg / 4] = 0;		/* ap_vld: clear on read */
		break;
	default:
		*val = m->regs[reg / 4];
		break;
	}
	spin_unlock_irqrestore(&m->lock, flags);
	return 0;
}

static int zt_model_reg_write(void *context, unsigned int reg,
			      unsigned int val)
{
	struct zt_model *m = context;
	unsigned long flags;
	bool raise = false;

	if (reg >= ZT_REG_SPAN || reg % 4)
		return -EINVAL;
	spin_lock_irqsave(&m->lock, flags);
	switch (reg) {
	case ZT_REG_CTRL:
		m->regs[0] = val & ZT_REG_CTRL_AUTO_RESTART;
		if (!(val & ZT_REG_CTRL_AP_START))
			break;
		if (m->busy)
			m->start_pending = true;	/* ap_ctrl_hs latches it */
		else
			zt_model_start(m);
		break;
	case ZT_REG_ISR:
		m->regs[reg / 4] ^= val & (ZT_REG_IRQ_DONE | ZT_REG_IRQ_READY);
		break;
	case ZT_REG_GIE:
	case ZT_REG_IER:
		m->regs[reg / 4] = val;
		/* enabling a raised status bit raises the line */
		raise = zt_model_irq_line(m);
		break;
	case ZT_REG_IDENT:
	case ZT_REG_IDENT_CTRL:
	case ZT_REG_VERSION:
	case ZT_REG_VERSION_CTRL:
		break;				/* read-only */
	default:
		m->regs[reg / 4] = val;
		break;
	}
	spin_unlock_irqrestore(&m->lock, flags);
	if (raise)
		zt_model_raise_irq(m);
	return 0;
}

/* The ap_rst_n pin: drops the job in flight, registers to reset values. */
void zt_model_reset(struct zt_model *m)
{
	spin_lock_irq(&m->lock);
	m->gen++;
	m->busy = false;
	m->start_pending = false;
	m->done_latched = false;
	memset(m->regs, 0, sizeof(m->regs));
	spin_unlock_irq(&m->lock);
	/* after this the old job touches no memory and raises nothing */
	cancel_delayed_work_sync(&m->work);
}

/* ------------------------------------------------------------------ */
/* debugfs fault knobs                                                 */
/* ------------------------------------------------------------------ */

static int zt_model_spurious_set(void *data, u64 val)
{
	zt_model_raise_irq(data);
	return 0;
}
DEFINE_DEBUGFS_ATTRIBUTE(zt_model_spurious_fops, NULL, zt_model_spurious_set,
			 "%llu\n");

void zt_model_debugfs(struct zt_model *m, struct dentry *dir)
{
	debugfs_create_u32("never_finish", 0600, dir, &m->never_finish);
	debugfs_create_u32("finish_late_ms", 0600, dir, &m->finish_late_ms);
	debugfs_create_file_unsafe("spurious_irq", 0200, dir, m,
				   &zt_model_spurious_fops);
}

/* ------------------------------------------------------------------ */
/* Set-up                                                              */
/* ------------------------------------------------------------------ */

static void zt_model_destroy(void *data)
{
	struct zt_model *m = data;

	zt_model_reset(m);
	destroy_workqueue(m->wq);
}

/*
 * Creates the model and its regmap; both are device-managed. The regmap
 * has the core's register table (zt_hw_regmap_config: readable, writeable
 * and precious registers) with the model's access callbacks.
 */
struct zt_model *zt_model_create(struct zt_dev *zt, struct regmap **regmap)
{
	struct regmap_config cfg = zt_hw_regmap_config;
	struct device *dev = zt->dev;
	struct zt_model *m;
	int i, ret;

	m = devm_kzalloc(dev, sizeof(*m), GFP_KERNEL);
	if (!m)
		return ERR_PTR(-ENOMEM);
	m->zt = zt;
	spin_lock_init(&m->lock);
	INIT_DELAYED_WORK(&m->work, zt_model_work);

	m->vsum = devm_kcalloc(dev, ZT_MAX_WIDTH, sizeof(*m->vsum),
			       GFP_KERNEL);
	if (!m->vsum)
		return ERR_PTR(-ENOMEM);
	for (i = 0; i < ZT_MODEL_ROWS; i++) {
		m->brow[i] = devm_kcalloc(dev, ZT_MAX_WIDTH,
					  sizeof(*m->brow[i]), GFP_KERNEL);
		if (!m->brow[i])
			return ERR_PTR(-ENOMEM);
	}

	m->wq = alloc_ordered_workqueue("zynqtag-model", 0);
	if (!m->wq)
		return ERR_PTR(-ENOMEM);
	ret = devm_add_action_or_reset(dev, zt_model_destroy, m);
	if (ret)
		return ERR_PTR(ret);

	cfg.name = "zynqtag-model";
	cfg.reg_read = zt_model_reg_read;
	cfg.reg_write = zt_model_reg_write;
	*regmap = devm_regmap_init(dev, NULL, m, &cfg);
	if (IS_ERR(*regmap))
		return ERR_CAST(*regmap);
	return m;
}
