// SPDX-License-Identifier: GPL-2.0
/*
 * zynqtag: V4L2 mem2mem driver for the zynqtag FPGA core.
 *
 * The core (an HLS block in the Zynq-7000's programmable logic) reads an
 * 8-bit grey frame, blurs it with a 7-tap Gaussian and writes the blurred
 * image and/or the gradient magnitude and direction planes, all by AXI
 * master DMA. The arithmetic is include/zynqtag/pixel.h.
 *
 * OUTPUT queue: V4L2_PIX_FMT_GREY. CAPTURE queue: V4L2_PIX_FMT_ZT_MAGTHETA
 * (two u16 planes) or V4L2_PIX_FMT_GREY (the blurred image). Multi-planar
 * API. The frame size is set on OUTPUT and CAPTURE follows it; so do the
 * colorimetry, and per buffer the timestamp, field and flags. The blur
 * sigma is a per-context control. The m2m scheduler shares the one core
 * between all open contexts.
 *
 * Completion is by interrupt (ap_done). A watchdog ends a job the core
 * never finishes: it pulses the core's reset line, waits for the core to
 * be idle, returns the job's buffers as errors and the device keeps
 * working. A core still busy after that (no reset line, or a reset that
 * did not take) may still be reading and writing those buffers, and with
 * ap_ctrl_hs its late ap_done would complete the next job: the device is
 * then marked dead (every queue errored, STREAMON fails with -EIO) until
 * it is rebound. A job is only started on an idle core. Interrupts with
 * no status are counted and ignored.
 *
 * Runtime PM drops the driver's enable of ap_clk while no queue streams.
 * Whether that stops the clock is the clock controller's business (Zynq's
 * FCLKs have no hardware gate, so FCLK0 keeps running); the driver makes
 * no register access without its own enable, and the MMIO regmap enables
 * the clock around each access anyway.
 *
 * Two compatibles: "zynqtag,fpga-core-1.0" is the core behind MMIO,
 * "zynqtag,model" is the register-level model in zynqtag-model.c behind a
 * regmap, so that everything above the register accesses is the same.
 * For the QEMU bench, bench_model=1 backs the core compatible with the
 * model too, so the core's own probe checks, reset rule and watchdog
 * budget run there.
 */

#include <linux/clk.h>
#include <linux/debugfs.h>
#include <linux/dma-mapping.h>
#include <linux/gpio/consumer.h>
#include <linux/interrupt.h>
#include <linux/module.h>
#include <linux/mod_devicetable.h>
#include <linux/of.h>
#include <linux/platform_device.h>
#include <linux/pm_runtime.h>
#include <linux/property.h>
#include <linux/regmap.h>
#include <linux/seq_file.h>
#include <linux/slab.h>
#include <media/v4l2-event.h>
#include <media/v4l2-ioctl.h>

#include "zynqtag.h"

static unsigned int watchdog_ms;
module_param(watchdog_ms, uint, 0644);
MODULE_PARM_DESC(watchdog_ms,
		 "job timeout in milliseconds, 0 = from the frame size (default)");

static bool bench_model;
module_param(bench_model, bool, 0444);
MODULE_PARM_DESC(bench_model,
		 "QEMU bench only: back zynqtag,fpga-core-1.0 nodes with the register model instead of MMIO");

#if !IS_ENABLED(CONFIG_PM)
/*
 * Without runtime PM nothing would ever resume the device: probe enables
 * the clock and the interrupt itself (zt_power_on) and remove turns them
 * off. Not tested: every kernel the bench runs has CONFIG_PM.
 */
#endif

/* Runtime-PM autosuspend delay: keeps the clock on between close bursts. */
#define ZT_AUTOSUSPEND_MS	100

/* Default frame: small enough for the model to be quick in QEMU. */
#define ZT_DEFAULT_WIDTH	320
#define ZT_DEFAULT_HEIGHT	240

/*
 * Watchdog budgets. The core moves one pixel per ap_clk cycle, so a frame
 * takes width * height cycles plus the pipeline fill; four times that at
 * the clock's measured rate covers HP-port stalls (the writes use 62.5%
 * of the port's peak, docs/hls.md) with room. The 200 ms base covers the
 * interrupt and work-queue latency of a loaded PS: the watchdog can only
 * fire late, never early, so the base costs nothing but recovery time
 * from a real hang. 2048x2048 at 100 MHz: 200 + 168 = 368 ms. The model
 * computes on a CPU emulated by QEMU, which is far slower and shared.
 */
const struct zt_variant zt_variant_core = {
	.model = false,
	.timeout_base_ms = 200,
	.timeout_cycle_mul = 4,
	.reset_required = true,
	.check_rate = true,
};

const struct zt_variant zt_variant_model = {
	.model = true,
	.timeout_base_ms = 2000,
	.timeout_per_mpix_ms = 5000,
};

/* Slowest ap_clk accepted: the reset timing of zynqtag-hw.c assumes it. */
#define ZT_MIN_CLK_HZ		10000000UL

static struct dentry *zt_debugfs_root;

/*
 * Live objects of the module, for leak checks (debugfs "live"): devices
 * stay allocated after an unbind until their last file handle is closed.
 */
static atomic_t zt_live_devs = ATOMIC_INIT(0);
static atomic_t zt_live_ctxs = ATOMIC_INIT(0);

/* ------------------------------------------------------------------ */
/* Formats                                                             */
/* ------------------------------------------------------------------ */

static const struct zt_fmt zt_out_fmts[] = {
	{
		.fourcc = V4L2_PIX_FMT_GREY,
		.num_planes = 1,
		.bpp = { 1 },
	},
};

static const struct zt_fmt zt_cap_fmts[] = {
	{
		.fourcc = V4L2_PIX_FMT_ZT_MAGTHETA,
		.num_planes = ZYNQTAG_MAGTHETA_NUM_PLANES,
		.bpp = { 2, 2 },
		.hw_planes = ZT_REG_PLANES_MAG | ZT_REG_PLANES_THETA,
	},
	{
		.fourcc = V4L2_PIX_FMT_GREY,
		.num_planes = 1,
		.bpp = { 1 },
		.hw_planes = ZT_REG_PLANES_BLUR,
	},
};

static const struct zt_fmt *zt_find_fmt(enum v4l2_buf_type type, u32 fourcc)
{
	const struct zt_fmt *fmts = V4L2_TYPE_IS_OUTPUT(type) ? zt_out_fmts :
								 zt_cap_fmts;
	unsigned int n = V4L2_TYPE_IS_OUTPUT(type) ? ARRAY_SIZE(zt_out_fmts) :
						     ARRAY_SIZE(zt_cap_fmts);
	unsigned int i;

	for (i = 0; i < n; i++)
		if (fmts[i].fourcc == fourcc)
			return &fmts[i];
	return NULL;
}

/* Colorimetry of the OUTPUT frames: any valid one, SRGB by default. */
static void zt_fix_colorimetry(struct v4l2_pix_format_mplane *pix)
{
	if (pix->colorspace == V4L2_COLORSPACE_DEFAULT ||
	    pix->colorspace > V4L2_COLORSPACE_DCI_P3) {
		pix->colorspace = V4L2_COLORSPACE_SRGB;
		pix->xfer_func = V4L2_XFER_FUNC_DEFAULT;
		pix->ycbcr_enc = V4L2_YCBCR_ENC_DEFAULT;
		pix->quantization = V4L2_QUANTIZATION_DEFAULT;
	}
	if (pix->xfer_func > V4L2_XFER_FUNC_SMPTE2084)
		pix->xfer_func = V4L2_XFER_FUNC_DEFAULT;
	if (pix->ycbcr_enc > V4L2_YCBCR_ENC_SMPTE240M)
		pix->ycbcr_enc = V4L2_YCBCR_ENC_DEFAULT;
	if (pix->quantization > V4L2_QUANTIZATION_LIM_RANGE)
		pix->quantization = V4L2_QUANTIZATION_DEFAULT;
}

/*
 * Clamps and aligns a format to what the core takes: sizes within the
 * synthesised maxima, each bytesperline at least the line rounded up to
 * whole 8-byte beats and a multiple of 8 (a larger one asked for is kept),
 * sizeimage = bytesperline * height. CAPTURE takes its size and
 * colorimetry from OUTPUT: the core does not scale.
 */
static void zt_try_pix(struct zt_ctx *ctx, enum v4l2_buf_type type,
		       struct v4l2_pix_format_mplane *pix)
{
	struct zt_dev *zt = ctx->zt;
	const struct zt_fmt *fmt = zt_find_fmt(type, pix->pixelformat);
	unsigned int p;

	if (!fmt) {
		fmt = V4L2_TYPE_IS_OUTPUT(type) ? &zt_out_fmts[0] :
						  &zt_cap_fmts[0];
		pix->pixelformat = fmt->fourcc;
	}
	if (V4L2_TYPE_IS_OUTPUT(type)) {
		pix->width = clamp_t(u32, pix->width, ZT_MIN_WIDTH,
				     zt->max_width);
		pix->height = clamp_t(u32, pix->height, ZT_MIN_HEIGHT,
				      zt->max_height);
		zt_fix_colorimetry(pix);
	} else {
		const struct v4l2_pix_format_mplane *out = &ctx->out.pix;

		pix->width = out->width;
		pix->height = out->height;
		/*
		 * Both formats report the source frame's colorimetry, the
		 * gradient planes too, though their values are no colours
		 * (V4L2_COLORSPACE_RAW would say so): the V4L2 rule for a
		 * mem2mem device that does no colour conversion, which
		 * v4l2-compliance enforces (CAPTURE's colorimetry must equal
		 * OUTPUT's, and follow it on S_FMT).
		 */
		pix->colorspace = out->colorspace;
		pix->xfer_func = out->xfer_func;
		pix->ycbcr_enc = out->ycbcr_enc;
		pix->quantization = out->quantization;
	}
	pix->field = V4L2_FIELD_NONE;
	pix->num_planes = fmt->num_planes;
	pix->flags = 0;
	for (p = 0; p < fmt->num_planes; p++) {
		struct v4l2_plane_pix_format *pf = &pix->plane_fmt[p];
		u32 min = ALIGN(pix->width * fmt->bpp[p], ZT_HW_BEAT_BYTES);

		pf->bytesperline = clamp_t(u32, ALIGN(pf->bytesperline,
						      ZT_HW_ALIGN),
					   min, ZT_MAX_BYTESPERLINE);
		pf->sizeimage = pf->bytesperline * pix->height;
		memset(pf->reserved, 0, sizeof(pf->reserved));
	}
	memset(pix->reserved, 0, sizeof(pix->reserved));
	memset(&pix->plane_fmt[fmt->num_planes], 0,
	       sizeof(pix->plane_fmt[0]) * (VIDEO_MAX_PLANES - fmt->num_planes));
}

static void zt_set_q_data(struct zt_ctx *ctx, enum v4l2_buf_type type,
			  const struct v4l2_pix_format_mplane *pix)
{
	struct zt_q_data *q = zt_q_data(ctx, type);

	q->pix = *pix;
	q->fmt = zt_find_fmt(type, pix->pixelformat);
}

/* Re-derives CAPTURE from OUTPUT, keeping its format and bytesperline. */
static void zt_update_cap(struct zt_ctx *ctx)
{
	struct v4l2_pix_format_mplane pix = ctx->cap.pix;

	zt_try_pix(ctx, V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE, &pix);
	zt_set_q_data(ctx, V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE, &pix);
}

static void zt_default_formats(struct zt_ctx *ctx)
{
	struct v4l2_pix_format_mplane pix = {
		.width = ZT_DEFAULT_WIDTH,
		.height = ZT_DEFAULT_HEIGHT,
		.pixelformat = V4L2_PIX_FMT_GREY,
	};

	zt_try_pix(ctx, V4L2_BUF_TYPE_VIDEO_OUTPUT_MPLANE, &pix);
	zt_set_q_data(ctx, V4L2_BUF_TYPE_VIDEO_OUTPUT_MPLANE, &pix);
	memset(&pix, 0, sizeof(pix));
	pix.pixelformat = V4L2_PIX_FMT_ZT_MAGTHETA;
	zt_try_pix(ctx, V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE, &pix);
	zt_set_q_data(ctx, V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE, &pix);
}

/* ------------------------------------------------------------------ */
/* Jobs: m2m callbacks, interrupt, watchdog                            */
/* ------------------------------------------------------------------ */

/* The watchdog budget of a job, milliseconds (see the variants). */
static unsigned int zt_timeout_ms(struct zt_dev *zt, const struct zt_job *job)
{
	const struct zt_variant *v = zt->variant;
	u64 pix = (u64)job->width * job->height;
	unsigned int ms;

	if (v->timeout_cycle_mul)
		ms = v->timeout_base_ms +
		     DIV64_U64_ROUND_UP(pix * v->timeout_cycle_mul * MSEC_PER_SEC,
					zt->clk_rate);
	else
		ms = v->timeout_base_ms +
		     DIV64_U64_ROUND_UP(pix * v->timeout_per_mpix_ms, 1000000);
	atomic_set(&zt->stats.budget_ms, ms);
	return watchdog_ms ? watchdog_ms : ms;
}

/*
 * Errors every queue of every open context: blocked DQBUF and poll
 * return at once (-EIO), QBUF fails until STREAMOFF. For a dead core and
 * for remove(). vb2_queue_error only sets a flag and wakes the waiters.
 */
static void zt_error_all_queues(struct zt_dev *zt)
{
	struct zt_ctx *ctx;
	unsigned long flags;

	/* irqsave: a dead core is found in device_run, maybe in an irq */
	spin_lock_irqsave(&zt->ctx_lock, flags);
	list_for_each_entry(ctx, &zt->ctxs, list) {
		vb2_queue_error(v4l2_m2m_get_src_vq(ctx->fh.m2m_ctx));
		vb2_queue_error(v4l2_m2m_get_dst_vq(ctx->fh.m2m_ctx));
	}
	spin_unlock_irqrestore(&zt->ctx_lock, flags);
}

/*
 * The core did not come back to idle: it may still move data in and out
 * of buffers that were handed back to userspace, and its late ap_done
 * would complete whatever job came next. Never start it again.
 */
void zt_mark_dead(struct zt_dev *zt, const char *why)
{
	unsigned long flags;
	bool was;

	spin_lock_irqsave(&zt->irqlock, flags);
	was = zt->dead;
	zt->dead = true;
	spin_unlock_irqrestore(&zt->irqlock, flags);
	if (was)
		return;
	dev_err(zt->dev,
		"core %s: device disabled (queues errored, STREAMON fails) until the core is reset and the driver rebound\n",
		why);
	zt_error_all_queues(zt);
}

/* Completes the job of ctx; its owner (irq or watchdog) has taken it. */
static void zt_job_finish(struct zt_dev *zt, struct zt_ctx *ctx,
			  enum vb2_buffer_state state)
{
	struct v4l2_m2m_ctx *m2m_ctx = ctx->fh.m2m_ctx;
	struct vb2_v4l2_buffer *src, *dst;
	unsigned long flags;

	src = v4l2_m2m_src_buf_remove(m2m_ctx);
	dst = v4l2_m2m_dst_buf_remove(m2m_ctx);
	if (src && dst) {
		src->sequence = ctx->out.sequence++;
		dst->sequence = ctx->cap.sequence++;
		/* timestamp, timecode, field and the frame flags */
		v4l2_m2m_buf_copy_metadata(src, dst, true);
	}
	if (src)
		v4l2_m2m_buf_done(src, state);
	if (dst)
		v4l2_m2m_buf_done(dst, state);
	v4l2_m2m_job_finish(zt->m2m_dev, m2m_ctx);

	/* now release may free the m2m context (see zt_ctx.finishing) */
	spin_lock_irqsave(&zt->irqlock, flags);
	ctx->finishing--;
	spin_unlock_irqrestore(&zt->irqlock, flags);
	wake_up_all(&zt->finish_wq);
}

/*
 * Called by the m2m core from the ioctl that made a job ready (QBUF,
 * STREAMON) or from v4l2_m2m_job_finish(), which the interrupt handler
 * calls: so possibly in hard interrupt context, never sleeping.
 */
static void zt_device_run(void *priv)
{
	struct zt_ctx *ctx = priv;
	struct zt_dev *zt = ctx->zt;
	const struct zt_q_data *out = &ctx->out, *cap = &ctx->cap;
	struct zt_buffer *src, *dst;
	struct zt_job job = {
		.width = out->pix.width,
		.height = out->pix.height,
		.src_stride = out->pix.plane_fmt[0].bytesperline,
		.planes = cap->fmt->hw_planes,
	};
	unsigned int timeout;
	unsigned long flags;

	src = zt_to_buffer(v4l2_m2m_next_src_buf(ctx->fh.m2m_ctx));
	dst = zt_to_buffer(v4l2_m2m_next_dst_buf(ctx->fh.m2m_ctx));
	job.src_addr = src->addr[0];
	if (job.planes & ZT_REG_PLANES_BLUR) {
		job.blur_stride = cap->pix.plane_fmt[0].bytesperline;
		job.blur_addr = dst->addr[0];
	} else {
		job.mag_stride = cap->pix.plane_fmt[ZYNQTAG_MAGTHETA_PLANE_MAG]
				 .bytesperline;
		job.mag_addr = dst->addr[ZYNQTAG_MAGTHETA_PLANE_MAG];
		job.theta_stride =
			cap->pix.plane_fmt[ZYNQTAG_MAGTHETA_PLANE_THETA]
			.bytesperline;
		job.theta_addr = dst->addr[ZYNQTAG_MAGTHETA_PLANE_THETA];
	}
	zt_blur_coefs_from_sigma(READ_ONCE(ctx->sigma_centi), &job.coefs);

	timeout = zt_timeout_ms(zt, &job);
	/* ap_start on a busy core would be latched and run later: never */
	if (!READ_ONCE(zt->dead) && !zt_hw_idle_atomic(zt))
		zt_mark_dead(zt, "busy before a start");
	spin_lock_irqsave(&zt->irqlock, flags);
	zt->curr_ctx = ctx;
	if (zt->dead) {
		/* end the job with an error from the watchdog, at once */
		zt->deadline = jiffies;
		mod_delayed_work(system_wq, &zt->watchdog, 0);
		spin_unlock_irqrestore(&zt->irqlock, flags);
		return;
	}
	zt->deadline = jiffies + msecs_to_jiffies(timeout);
	mod_delayed_work(system_wq, &zt->watchdog, msecs_to_jiffies(timeout));
	spin_unlock_irqrestore(&zt->irqlock, flags);

	atomic_inc(&zt->stats.jobs);
	zt_hw_start(zt, &job);
}

static const struct v4l2_m2m_ops zt_m2m_ops = {
	.device_run = zt_device_run,
};

static irqreturn_t zt_irq(int irq, void *data)
{
	struct zt_dev *zt = data;
	struct zt_ctx *ctx;
	u32 status;

	/* under irqlock: the watchdog reads and acks ISR the same way */
	spin_lock(&zt->irqlock);
	status = zt_hw_irq_status(zt);
	if (!status) {
		spin_unlock(&zt->irqlock);
		atomic_inc(&zt->stats.spurious);
		return IRQ_NONE;
	}
	zt_hw_irq_ack(zt, status);
	ctx = zt->curr_ctx;
	zt->curr_ctx = NULL;
	if (ctx)
		ctx->finishing++;
	spin_unlock(&zt->irqlock);
	if (!ctx) {
		/* a done after the watchdog took the job */
		atomic_inc(&zt->stats.stale);
		return IRQ_HANDLED;
	}
	cancel_delayed_work(&zt->watchdog);
	atomic_inc(&zt->stats.done);
	zt_job_finish(zt, ctx, VB2_BUF_STATE_DONE);
	return IRQ_HANDLED;
}

/*
 * After a timeout, before the job's buffers go back to userspace: the
 * core must be idle. With a reset line, pulse it; without, the core can
 * only be waited for (one more budget): a job that finishes late still
 * leaves the core usable, its ap_done is consumed here (counted as
 * stale) so it cannot complete the next job. A core still busy is dead.
 */
static void zt_watchdog_recover(struct zt_dev *zt, struct zt_ctx *ctx)
{
	unsigned int budget = atomic_read(&zt->stats.budget_ms);
	u32 isr;

	if (zt->reset_gpio) {
		dev_err_ratelimited(zt->dev,
				    "job timed out after %u ms (%d so far): resetting the core\n",
				    watchdog_ms ? watchdog_ms : budget,
				    atomic_read(&zt->stats.timeouts));
		if (zt_hw_reset(zt))
			zt_mark_dead(zt, "still busy after a reset");
		return;
	}
	if (!zt_hw_wait_idle(zt, watchdog_ms ? watchdog_ms : budget)) {
		zt_mark_dead(zt, "still busy after a timeout, and no reset-gpios to reset it");
		return;
	}
	spin_lock_irq(&zt->irqlock);
	isr = zt_hw_irq_status(zt);
	if (isr) {
		zt_hw_irq_ack(zt, isr);
		atomic_inc(&zt->stats.stale);
	}
	spin_unlock_irq(&zt->irqlock);
	dev_err_ratelimited(zt->dev,
			    "job timed out (%d so far): the core finished it late (no reset-gpios)\n",
			    atomic_read(&zt->stats.timeouts));
}

static void zt_watchdog(struct work_struct *work)
{
	struct zt_dev *zt = container_of(to_delayed_work(work), struct zt_dev,
					 watchdog);
	struct zt_ctx *ctx;

	spin_lock_irq(&zt->irqlock);
	ctx = zt->curr_ctx;
	if (ctx && time_before(jiffies, zt->deadline)) {
		/* armed for an earlier job: wait for this one's deadline */
		mod_delayed_work(system_wq, &zt->watchdog,
				 zt->deadline - jiffies);
		ctx = NULL;
	} else {
		zt->curr_ctx = NULL;
		if (ctx)
			ctx->finishing++;
	}
	spin_unlock_irq(&zt->irqlock);
	if (!ctx)
		return;
	if (zt->dead) {
		/* a job scheduled after the core died: not started */
		zt_job_finish(zt, ctx, VB2_BUF_STATE_ERROR);
		return;
	}

	atomic_inc(&zt->stats.timeouts);
	zt_watchdog_recover(zt, ctx);
	zt_job_finish(zt, ctx, VB2_BUF_STATE_ERROR);
}

/* ------------------------------------------------------------------ */
/* Controls                                                            */
/* ------------------------------------------------------------------ */

static int zt_s_ctrl(struct v4l2_ctrl *ctrl)
{
	struct zt_ctx *ctx = container_of(ctrl->handler, struct zt_ctx, hdl);

	switch (ctrl->id) {
	case V4L2_CID_ZYNQTAG_BLUR_SIGMA:
		/* read by device_run of the next job */
		WRITE_ONCE(ctx->sigma_centi, ctrl->val);
		return 0;
	default:
		return -EINVAL;
	}
}

static const struct v4l2_ctrl_ops zt_ctrl_ops = {
	.s_ctrl = zt_s_ctrl,
};

static const struct v4l2_ctrl_config zt_ctrl_sigma = {
	.ops = &zt_ctrl_ops,
	.id = V4L2_CID_ZYNQTAG_BLUR_SIGMA,
	.name = "Blur Sigma (1/100 pixel)",
	.type = V4L2_CTRL_TYPE_INTEGER,
	.min = 0,
	.max = ZT_SIGMA_MAX_CENTI,
	.step = 1,
	.def = ZT_SIGMA_DEFAULT_CENTI,
};

/* ------------------------------------------------------------------ */
/* ioctls                                                              */
/* ------------------------------------------------------------------ */

static int zt_querycap(struct file *file, void *priv,
		       struct v4l2_capability *cap)
{
	struct zt_dev *zt = video_drvdata(file);

	strscpy(cap->driver, ZYNQTAG_DRIVER_NAME, sizeof(cap->driver));
	strscpy(cap->card, zt->variant->model ? "zynqtag model" : "zynqtag core",
		sizeof(cap->card));
	snprintf(cap->bus_info, sizeof(cap->bus_info), "platform:%s",
		 dev_name(zt->dev));
	return 0;
}

static int zt_enum_fmt(struct file *file, void *priv, struct v4l2_fmtdesc *f)
{
	const struct zt_fmt *fmts = V4L2_TYPE_IS_OUTPUT(f->type) ? zt_out_fmts :
								    zt_cap_fmts;
	unsigned int n = V4L2_TYPE_IS_OUTPUT(f->type) ? ARRAY_SIZE(zt_out_fmts) :
							ARRAY_SIZE(zt_cap_fmts);

	if (f->index >= n)
		return -EINVAL;
	f->pixelformat = fmts[f->index].fourcc;
	/* the core fills in the names of the standard formats */
	if (f->pixelformat == V4L2_PIX_FMT_ZT_MAGTHETA)
		strscpy(f->description, "zynqtag Magnitude+Theta 16-bit",
			sizeof(f->description));
	return 0;
}

/*
 * The format ioctls run without the video device's lock (vfd.lock is
 * NULL): each takes its own context's vb_mutex, which the queue ioctls
 * of that context hold too.
 */
static int zt_g_fmt(struct file *file, void *priv, struct v4l2_format *f)
{
	struct zt_ctx *ctx = zt_fh_to_ctx(priv);

	mutex_lock(&ctx->vb_mutex);
	f->fmt.pix_mp = zt_q_data(ctx, f->type)->pix;
	mutex_unlock(&ctx->vb_mutex);
	return 0;
}

static int zt_try_fmt(struct file *file, void *priv, struct v4l2_format *f)
{
	struct zt_ctx *ctx = zt_fh_to_ctx(priv);

	mutex_lock(&ctx->vb_mutex);
	zt_try_pix(ctx, f->type, &f->fmt.pix_mp);
	mutex_unlock(&ctx->vb_mutex);
	return 0;
}

static int zt_s_fmt_locked(struct zt_ctx *ctx, struct v4l2_format *f)
{
	struct v4l2_pix_format_mplane *pix = &f->fmt.pix_mp;
	struct vb2_queue *vq, *cap_vq;

	vq = v4l2_m2m_get_vq(ctx->fh.m2m_ctx, f->type);
	if (vb2_is_busy(vq))
		return -EBUSY;
	zt_try_pix(ctx, f->type, pix);
	if (V4L2_TYPE_IS_OUTPUT(f->type)) {
		/* a new size would not fit CAPTURE buffers already allocated */
		cap_vq = v4l2_m2m_get_vq(ctx->fh.m2m_ctx,
					 V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE);
		if (vb2_is_busy(cap_vq) &&
		    (pix->width != ctx->cap.pix.width ||
		     pix->height != ctx->cap.pix.height))
			return -EBUSY;
		zt_set_q_data(ctx, f->type, pix);
		zt_update_cap(ctx);
	} else {
		zt_set_q_data(ctx, f->type, pix);
	}
	return 0;
}

static int zt_s_fmt(struct file *file, void *priv, struct v4l2_format *f)
{
	struct zt_ctx *ctx = zt_fh_to_ctx(priv);
	int ret;

	mutex_lock(&ctx->vb_mutex);
	ret = zt_s_fmt_locked(ctx, f);
	mutex_unlock(&ctx->vb_mutex);
	return ret;
}

static int zt_enum_framesizes(struct file *file, void *priv,
			      struct v4l2_frmsizeenum *fsize)
{
	struct zt_dev *zt = video_drvdata(file);

	if (fsize->index ||
	    (!zt_find_fmt(V4L2_BUF_TYPE_VIDEO_OUTPUT_MPLANE,
			  fsize->pixel_format) &&
	     !zt_find_fmt(V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE,
			  fsize->pixel_format)))
		return -EINVAL;
	fsize->type = V4L2_FRMSIZE_TYPE_STEPWISE;
	fsize->stepwise.min_width = ZT_MIN_WIDTH;
	fsize->stepwise.max_width = zt->max_width;
	fsize->stepwise.step_width = 1;
	fsize->stepwise.min_height = ZT_MIN_HEIGHT;
	fsize->stepwise.max_height = zt->max_height;
	fsize->stepwise.step_height = 1;
	return 0;
}

static const struct v4l2_ioctl_ops zt_ioctl_ops = {
	.vidioc_querycap = zt_querycap,

	.vidioc_enum_fmt_vid_cap = zt_enum_fmt,
	.vidioc_g_fmt_vid_cap_mplane = zt_g_fmt,
	.vidioc_try_fmt_vid_cap_mplane = zt_try_fmt,
	.vidioc_s_fmt_vid_cap_mplane = zt_s_fmt,

	.vidioc_enum_fmt_vid_out = zt_enum_fmt,
	.vidioc_g_fmt_vid_out_mplane = zt_g_fmt,
	.vidioc_try_fmt_vid_out_mplane = zt_try_fmt,
	.vidioc_s_fmt_vid_out_mplane = zt_s_fmt,

	.vidioc_enum_framesizes = zt_enum_framesizes,

	.vidioc_reqbufs = v4l2_m2m_ioctl_reqbufs,
	.vidioc_querybuf = v4l2_m2m_ioctl_querybuf,
	.vidioc_qbuf = v4l2_m2m_ioctl_qbuf,
	.vidioc_dqbuf = v4l2_m2m_ioctl_dqbuf,
	.vidioc_prepare_buf = v4l2_m2m_ioctl_prepare_buf,
	.vidioc_create_bufs = v4l2_m2m_ioctl_create_bufs,
	.vidioc_expbuf = v4l2_m2m_ioctl_expbuf,

	.vidioc_streamon = v4l2_m2m_ioctl_streamon,
	.vidioc_streamoff = v4l2_m2m_ioctl_streamoff,

	.vidioc_subscribe_event = v4l2_ctrl_subscribe_event,
	.vidioc_unsubscribe_event = v4l2_event_unsubscribe,
};

/* ------------------------------------------------------------------ */
/* File operations                                                     */
/* ------------------------------------------------------------------ */

static int zt_open(struct file *file)
{
	struct zt_dev *zt = video_drvdata(file);
	struct zt_ctx *ctx;
	int ret;

	ctx = kzalloc(sizeof(*ctx), GFP_KERNEL);
	if (!ctx)
		return -ENOMEM;
	ctx->zt = zt;
	ctx->sigma_centi = ZT_SIGMA_DEFAULT_CENTI;
	mutex_init(&ctx->vb_mutex);
	INIT_LIST_HEAD(&ctx->list);

	v4l2_fh_init(&ctx->fh, video_devdata(file));
	file->private_data = &ctx->fh;

	v4l2_ctrl_handler_init(&ctx->hdl, 1);
	v4l2_ctrl_new_custom(&ctx->hdl, &zt_ctrl_sigma, NULL);
	if (ctx->hdl.error) {
		ret = ctx->hdl.error;
		goto err_hdl;
	}
	ctx->fh.ctrl_handler = &ctx->hdl;
	v4l2_ctrl_handler_setup(&ctx->hdl);

	zt_default_formats(ctx);

	ctx->fh.m2m_ctx = v4l2_m2m_ctx_init(zt->m2m_dev, ctx, zt_buf_queue_init);
	if (IS_ERR(ctx->fh.m2m_ctx)) {
		ret = PTR_ERR(ctx->fh.m2m_ctx);
		goto err_hdl;
	}
	ctx->fh.m2m_ctx->q_lock = &ctx->vb_mutex;
	v4l2_fh_add(&ctx->fh);
	spin_lock_irq(&zt->ctx_lock);
	list_add_tail(&ctx->list, &zt->ctxs);
	spin_unlock_irq(&zt->ctx_lock);
	atomic_inc(&zt_live_ctxs);
	return 0;

err_hdl:
	v4l2_ctrl_handler_free(&ctx->hdl);
	v4l2_fh_exit(&ctx->fh);
	mutex_destroy(&ctx->vb_mutex);
	kfree(ctx);
	return ret;
}

static bool zt_ctx_finished(struct zt_dev *zt, struct zt_ctx *ctx)
{
	bool done;

	spin_lock_irq(&zt->irqlock);
	done = !ctx->finishing;
	spin_unlock_irq(&zt->irqlock);
	return done;
}

static int zt_release(struct file *file)
{
	struct zt_dev *zt = video_drvdata(file);
	struct zt_ctx *ctx = zt_fh_to_ctx(file->private_data);
	struct v4l2_m2m_ctx *m2m_ctx = ctx->fh.m2m_ctx;

	spin_lock_irq(&zt->ctx_lock);
	list_del(&ctx->list);
	spin_unlock_irq(&zt->ctx_lock);
	v4l2_fh_del(&ctx->fh);
	v4l2_fh_exit(&ctx->fh);
	/*
	 * Under this context's lock only. Stopping both queues waits for
	 * the job in flight (at worst a watchdog period) and lets no new one
	 * be scheduled; the finish of that job still reads the m2m context
	 * after it wakes the wait, so the context is freed only once that
	 * finish has returned.
	 */
	mutex_lock(&ctx->vb_mutex);
	v4l2_m2m_streamoff(file, m2m_ctx, v4l2_m2m_get_src_vq(m2m_ctx)->type);
	v4l2_m2m_streamoff(file, m2m_ctx, v4l2_m2m_get_dst_vq(m2m_ctx)->type);
	wait_event(zt->finish_wq, zt_ctx_finished(zt, ctx));
	v4l2_m2m_ctx_release(m2m_ctx);
	mutex_unlock(&ctx->vb_mutex);
	v4l2_ctrl_handler_free(&ctx->hdl);
	mutex_destroy(&ctx->vb_mutex);
	kfree(ctx);
	atomic_dec(&zt_live_ctxs);
	return 0;
}

static const struct v4l2_file_operations zt_fops = {
	.owner = THIS_MODULE,
	.open = zt_open,
	.release = zt_release,
	.poll = v4l2_m2m_fop_poll,
	.unlocked_ioctl = video_ioctl2,
	.mmap = v4l2_m2m_fop_mmap,
};

/* ------------------------------------------------------------------ */
/* Power management                                                    */
/* ------------------------------------------------------------------ */

/*
 * Turns the core's side on: the driver's enable of ap_clk, the interrupt
 * registers (the core is idle: nothing runs while no queue streams), the
 * interrupt. And off again, in the reverse order.
 */
static int zt_power_on(struct zt_dev *zt)
{
	int ret;

	ret = clk_prepare_enable(zt->clk);
	if (ret)
		return ret;
	zt_hw_init(zt);
	enable_irq(zt->irq);
	return 0;
}

static void zt_power_off(struct zt_dev *zt)
{
	/* no register access (the irq handler's) without the clock */
	disable_irq(zt->irq);
	clk_disable_unprepare(zt->clk);
}

static int zt_runtime_suspend(struct device *dev)
{
	zt_power_off(dev_get_drvdata(dev));
	return 0;
}

static int zt_runtime_resume(struct device *dev)
{
	return zt_power_on(dev_get_drvdata(dev));
}

static int zt_suspend(struct device *dev)
{
	struct zt_dev *zt = dev_get_drvdata(dev);

	/* waits for the job in flight and holds back the next */
	v4l2_m2m_suspend(zt->m2m_dev);
	return pm_runtime_force_suspend(dev);
}

static int zt_resume(struct device *dev)
{
	struct zt_dev *zt = dev_get_drvdata(dev);
	int ret;

	ret = pm_runtime_force_resume(dev);
	if (ret)
		return ret;
	v4l2_m2m_resume(zt->m2m_dev);
	return 0;
}

static const struct dev_pm_ops zt_pm_ops = {
	SYSTEM_SLEEP_PM_OPS(zt_suspend, zt_resume)
	RUNTIME_PM_OPS(zt_runtime_suspend, zt_runtime_resume, NULL)
};

/* ------------------------------------------------------------------ */
/* debugfs                                                             */
/* ------------------------------------------------------------------ */

static int zt_stats_show(struct seq_file *s, void *unused)
{
	struct zt_dev *zt = s->private;

	seq_printf(s, "jobs %d\ndone %d\ntimeouts %d\nspurious %d\nstale %d\n",
		   atomic_read(&zt->stats.jobs), atomic_read(&zt->stats.done),
		   atomic_read(&zt->stats.timeouts),
		   atomic_read(&zt->stats.spurious),
		   atomic_read(&zt->stats.stale));
	seq_printf(s, "resets %d\nbudget_ms %d\ndead %d\nreset_line %d\nclk_hz %lu\nident %#x\nversion %#x\n",
		   atomic_read(&zt->stats.resets),
		   atomic_read(&zt->stats.budget_ms), READ_ONCE(zt->dead),
		   !!zt->reset_gpio, zt->clk_rate, zt->ident, zt->version);
	return 0;
}
DEFINE_SHOW_ATTRIBUTE(zt_stats);

static int zt_live_show(struct seq_file *s, void *unused)
{
	seq_printf(s, "devices %d\ncontexts %d\n", atomic_read(&zt_live_devs),
		   atomic_read(&zt_live_ctxs));
	return 0;
}
DEFINE_SHOW_ATTRIBUTE(zt_live);

static void zt_debugfs_init(struct zt_dev *zt)
{
	zt->debugfs = debugfs_create_dir(dev_name(zt->dev), zt_debugfs_root);
	debugfs_create_file("stats", 0400, zt->debugfs, zt, &zt_stats_fops);
	if (zt->model)
		zt_model_debugfs(zt->model, zt->debugfs);
}

/* ------------------------------------------------------------------ */
/* Probe and remove                                                    */
/* ------------------------------------------------------------------ */

/* Last reference gone: after remove() and the last close. */
static void zt_vfd_release(struct video_device *vfd)
{
	struct zt_dev *zt = container_of(vfd, struct zt_dev, vfd);

	v4l2_m2m_release(zt->m2m_dev);
	v4l2_device_unregister(&zt->v4l2_dev);
	mutex_destroy(&zt->pm_lock);
	kfree(zt);
	atomic_dec(&zt_live_devs);
}

static const struct video_device zt_vfd_template = {
	.name = ZYNQTAG_DRIVER_NAME,
	.vfl_dir = VFL_DIR_M2M,
	.fops = &zt_fops,
	.ioctl_ops = &zt_ioctl_ops,
	.minor = -1,
	.release = zt_vfd_release,
	.device_caps = V4L2_CAP_VIDEO_M2M_MPLANE | V4L2_CAP_STREAMING,
};

static int zt_parse_dt(struct zt_dev *zt)
{
	struct device *dev = zt->dev;

	zt->max_width = ZT_MAX_WIDTH;
	zt->max_height = ZT_MAX_HEIGHT;
	device_property_read_u32(dev, "zynqtag,max-width", &zt->max_width);
	device_property_read_u32(dev, "zynqtag,max-height", &zt->max_height);
	if (zt->max_width < ZT_MIN_WIDTH || zt->max_width > ZT_MAX_WIDTH ||
	    zt->max_height < ZT_MIN_HEIGHT || zt->max_height > ZT_MAX_HEIGHT)
		return dev_err_probe(dev, -EINVAL,
				     "zynqtag,max-width/height out of range\n");
	return 0;
}

/*
 * A register access to the PL before its bitstream is loaded hangs the
 * CPU on M_AXI_GP0. The overlays put the node under the FPGA region, whose
 * driver creates it only after the FPGA manager has programmed the
 * bitstream (or, for a tree merged at boot, because the boot loader did);
 * a core node anywhere else is refused before any access.
 */
static int zt_check_pl(struct zt_dev *zt)
{
	struct device_node *parent = of_get_parent(zt->dev->of_node);
	bool region = parent && of_device_is_compatible(parent, "fpga-region");

	of_node_put(parent);
	if (region)
		return 0;
	return dev_err_probe(zt->dev, -ENODEV,
			     "not under an FPGA region: cannot know that the PL is programmed, refusing to touch its registers\n");
}

static int zt_init_regs(struct zt_dev *zt, struct platform_device *pdev)
{
	struct device *dev = &pdev->dev;
	struct resource *res;
	void __iomem *base;
	int ret;

	res = platform_get_resource(pdev, IORESOURCE_MEM, 0);
	if (!res || resource_size(res) < ZT_REG_SPAN)
		return dev_err_probe(dev, -EINVAL,
				     "reg must span at least %#x bytes\n",
				     ZT_REG_SPAN);
	if (zt->variant->model || bench_model) {
		/* the model answers the accesses itself; reg is not mapped */
		zt->model = zt_model_create(zt, &zt->regmap);
		if (IS_ERR(zt->model))
			return dev_err_probe(dev, PTR_ERR(zt->model),
					     "cannot create the model\n");
		return 0;
	}
	ret = zt_check_pl(zt);
	if (ret)
		return ret;
	base = devm_ioremap_resource(dev, res);
	if (IS_ERR(base))
		return PTR_ERR(base);
	zt->regmap = zt_hw_regmap_mmio(zt, base);
	if (IS_ERR(zt->regmap))
		return dev_err_probe(dev, PTR_ERR(zt->regmap),
				     "cannot create the regmap\n");
	return 0;
}

/*
 * ap_clk: the overlay sets FCLK0 with assigned-clock-rates to the rate
 * the bitstream was built (timing-closed) for, and the clock framework has
 * applied it before probe. A faster clock breaks timing; a slower one only
 * slows the core (the watchdog budget follows the measured rate).
 */
static int zt_check_clock(struct zt_dev *zt)
{
	struct device *dev = zt->dev;
	u32 built = 0;

	zt->clk_rate = clk_get_rate(zt->clk);
	if (!zt->variant->check_rate)
		return 0;
	if (device_property_read_u32(dev, "assigned-clock-rates", &built) ||
	    !built)
		return dev_err_probe(dev, -EINVAL,
				     "no assigned-clock-rates: the rate of ap_clk the bitstream was built for\n");
	if (zt->clk_rate < ZT_MIN_CLK_HZ ||
	    zt->clk_rate > built + built / 1000)
		return dev_err_probe(dev, -EINVAL,
				     "ap_clk runs at %lu Hz, the bitstream needs %lu..%u Hz\n",
				     zt->clk_rate, ZT_MIN_CLK_HZ, built);
	return 0;
}

/*
 * With the clock on: pulse the reset (the core may be anywhere after a
 * previous driver or a warm reboot), wait for idle, identify the core.
 */
static int zt_probe_hw(struct zt_dev *zt)
{
	int ret;

	if (IS_ENABLED(CONFIG_PM))
		ret = pm_runtime_resume_and_get(zt->dev);
	else
		ret = zt_power_on(zt);
	if (ret)
		return dev_err_probe(zt->dev, ret, "cannot power the core\n");
	ret = zt_hw_reset(zt);
	if (ret)
		dev_err_probe(zt->dev, -EIO, "core busy at probe%s\n",
			      zt->reset_gpio ? " after a reset" :
					       ", and no reset-gpios to reset it");
	else
		ret = zt_hw_check_ident(zt);
	if (!ret)
		zt_hw_init(zt);
	if (IS_ENABLED(CONFIG_PM))
		pm_runtime_put_autosuspend(zt->dev);
	else if (ret)
		zt_power_off(zt);
	return ret;
}

static int zt_probe(struct platform_device *pdev)
{
	struct device *dev = &pdev->dev;
	struct zt_dev *zt;
	int ret;

	zt = kzalloc(sizeof(*zt), GFP_KERNEL);
	if (!zt)
		return -ENOMEM;
	zt->dev = dev;
	zt->variant = device_get_match_data(dev);
	mutex_init(&zt->pm_lock);
	spin_lock_init(&zt->irqlock);
	init_waitqueue_head(&zt->finish_wq);
	spin_lock_init(&zt->ctx_lock);
	INIT_LIST_HEAD(&zt->ctxs);
	INIT_DELAYED_WORK(&zt->watchdog, zt_watchdog);
	platform_set_drvdata(pdev, zt);

	ret = zt_parse_dt(zt);
	if (ret)
		goto err_free;
	ret = zt_init_regs(zt, pdev);
	if (ret)
		goto err_free;

	zt->clk = devm_clk_get(dev, "ap_clk");
	if (IS_ERR(zt->clk)) {
		ret = dev_err_probe(dev, PTR_ERR(zt->clk), "no ap_clk\n");
		goto err_free;
	}
	ret = zt_check_clock(zt);
	if (ret)
		goto err_free;
	/* deasserted; zt_probe_hw pulses it */
	zt->reset_gpio = devm_gpiod_get_optional(dev, "reset", GPIOD_OUT_LOW);
	if (IS_ERR(zt->reset_gpio)) {
		ret = dev_err_probe(dev, PTR_ERR(zt->reset_gpio),
				    "bad reset-gpios\n");
		goto err_free;
	}
	if (!zt->reset_gpio && zt->variant->reset_required)
		dev_warn(dev, "no reset-gpios: a hung core cannot be recovered, the device goes dead at its first timeout\n");

	zt->irq = platform_get_irq(pdev, 0);
	if (zt->irq < 0) {
		ret = zt->irq;
		goto err_free;
	}
	/* enabled by zt_power_on, disabled by zt_power_off */
	ret = devm_request_irq(dev, zt->irq, zt_irq, IRQF_NO_AUTOEN,
			       dev_name(dev), zt);
	if (ret) {
		dev_err_probe(dev, ret, "cannot request irq %d\n", zt->irq);
		goto err_free;
	}

	/* the AXI master's address registers are 32 bits wide */
	ret = dma_set_mask_and_coherent(dev, DMA_BIT_MASK(32));
	if (ret) {
		dev_err_probe(dev, ret, "no 32-bit DMA\n");
		goto err_free;
	}
	/* imported DMABUFs must map as one contiguous segment */
	ret = zt_dma_set_max_seg_size(dev, UINT_MAX);
	if (ret)
		goto err_free;

	pm_runtime_set_autosuspend_delay(dev, ZT_AUTOSUSPEND_MS);
	pm_runtime_use_autosuspend(dev);
	pm_runtime_enable(dev);

	ret = zt_probe_hw(zt);
	if (ret)
		goto err_pm;

	ret = v4l2_device_register(dev, &zt->v4l2_dev);
	if (ret)
		goto err_hw;

	zt->m2m_dev = v4l2_m2m_init(&zt_m2m_ops);
	if (IS_ERR(zt->m2m_dev)) {
		ret = PTR_ERR(zt->m2m_dev);
		v4l2_err(&zt->v4l2_dev, "cannot init the m2m device\n");
		goto err_v4l2;
	}

	zt->vfd = zt_vfd_template;
	/* no device-wide lock: every context locks itself (zt_ctx) */
	zt->vfd.lock = NULL;
	zt->vfd.v4l2_dev = &zt->v4l2_dev;
	video_set_drvdata(&zt->vfd, zt);
	zt_debugfs_init(zt);

	/* last: from here on userspace can open the device */
	ret = video_register_device(&zt->vfd, VFL_TYPE_VIDEO, -1);
	if (ret) {
		v4l2_err(&zt->v4l2_dev, "cannot register the video device\n");
		goto err_m2m;
	}
	atomic_inc(&zt_live_devs);
	dev_info(dev, "%s%s registered as %s, max %ux%u, irq %d, ap_clk %lu Hz, %s, core %#x v%u.%u\n",
		 zt->variant->model ? "model" : "core",
		 zt->model && !zt->variant->model ? " (bench model)" : "",
		 video_device_node_name(&zt->vfd), zt->max_width,
		 zt->max_height, zt->irq, zt->clk_rate,
		 zt->reset_gpio ? "reset line" : "no reset line", zt->ident,
		 ZT_VERSION_GET_MAJOR(zt->version),
		 ZT_VERSION_GET_MINOR(zt->version));
	return 0;

err_m2m:
	debugfs_remove_recursive(zt->debugfs);
	v4l2_m2m_release(zt->m2m_dev);
err_v4l2:
	v4l2_device_unregister(&zt->v4l2_dev);
err_hw:
	if (!IS_ENABLED(CONFIG_PM))
		zt_power_off(zt);
err_pm:
	pm_runtime_disable(dev);
	if (IS_ENABLED(CONFIG_PM) && !pm_runtime_status_suspended(dev))
		zt_power_off(zt);
	pm_runtime_set_suspended(dev);
	pm_runtime_dont_use_autosuspend(dev);
err_free:
	mutex_destroy(&zt->pm_lock);
	kfree(zt);
	return ret;
}

/*
 * Unbind, possibly with file handles open, streaming, or asleep in DQBUF
 * or poll. After this no job runs and nothing touches the hardware; the
 * handles see -ENODEV (a sleeper wakes with -EIO first) and zt itself
 * lives on until the last one is closed (zt_vfd_release).
 */
static void zt_remove(struct platform_device *pdev)
{
	struct zt_dev *zt = platform_get_drvdata(pdev);
	struct device *dev = &pdev->dev;

	/* waits for the job in flight (at worst the watchdog ends it) */
	v4l2_m2m_suspend(zt->m2m_dev);

	mutex_lock(&zt->pm_lock);
	zt->unbound = true;
	/* the references of queues still streaming in open handles */
	while (zt->pm_users) {
		zt->pm_users--;
		pm_runtime_put_noidle(dev);
	}
	mutex_unlock(&zt->pm_lock);

	/* wake every waiter of every context before the node goes */
	zt_error_all_queues(zt);

	debugfs_remove_recursive(zt->debugfs);
	cancel_delayed_work_sync(&zt->watchdog);

	pm_runtime_disable(dev);
	if (!IS_ENABLED(CONFIG_PM) || !pm_runtime_status_suspended(dev))
		zt_power_off(zt);
	pm_runtime_set_suspended(dev);
	pm_runtime_dont_use_autosuspend(dev);

	/*
	 * Last: with no handle open this frees zt (zt_vfd_release); open
	 * handles now get -ENODEV and the last close frees it.
	 */
	video_unregister_device(&zt->vfd);
}

#if ZT_REMOVE_RETURNS_INT
static int zt_remove_int(struct platform_device *pdev)
{
	zt_remove(pdev);
	return 0;
}
#endif

static const struct of_device_id zt_of_match[] = {
	{ .compatible = "zynqtag,fpga-core-1.0", .data = &zt_variant_core },
	{ .compatible = "zynqtag,model", .data = &zt_variant_model },
	{ }
};

/*
 * The module aliases that MODULE_DEVICE_TABLE(of, ...) would generate,
 * spelled out: Debian's armhf headers build modules with the host's
 * (x86-64) modpost, whose device-table layout does not match 32-bit ARM's
 * and rejects the table. The aliases are what udev needs to autoload.
 */
MODULE_ALIAS("of:N*T*Czynqtag,fpga-core-1.0");
MODULE_ALIAS("of:N*T*Czynqtag,fpga-core-1.0C*");
MODULE_ALIAS("of:N*T*Czynqtag,model");
MODULE_ALIAS("of:N*T*Czynqtag,modelC*");

static struct platform_driver zt_driver = {
	.probe = zt_probe,
#if ZT_REMOVE_RETURNS_INT
	.remove = zt_remove_int,
#else
	.remove = zt_remove,
#endif
	.driver = {
		.name = ZYNQTAG_DRIVER_NAME,
		.of_match_table = zt_of_match,
		.pm = pm_ptr(&zt_pm_ops),
	},
};

static int __init zt_init(void)
{
	int ret;

	zt_debugfs_root = debugfs_create_dir(ZYNQTAG_DRIVER_NAME, NULL);
	debugfs_create_file("live", 0400, zt_debugfs_root, NULL, &zt_live_fops);
	ret = platform_driver_register(&zt_driver);
	if (ret)
		debugfs_remove_recursive(zt_debugfs_root);
	return ret;
}
module_init(zt_init);

static void __exit zt_exit(void)
{
	platform_driver_unregister(&zt_driver);
	debugfs_remove_recursive(zt_debugfs_root);
}
module_exit(zt_exit);

MODULE_DESCRIPTION("zynqtag FPGA core: V4L2 mem2mem blur and gradient driver");
MODULE_AUTHOR("zynqtag developers");
MODULE_LICENSE("GPL");
