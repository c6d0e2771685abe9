/* SPDX-License-Identifier: GPL-2.0 */
/*
 * zynqtag: private definitions of the V4L2 mem2mem driver for the zynqtag
 * FPGA core (Gaussian blur, gradient magnitude and direction).
 *
 * Files:
 *   zynqtag-core.c   V4L2 glue: formats, controls, ioctls, m2m ops,
 *                    interrupt, watchdog, probe/remove, runtime PM
 *   zynqtag-buf.c    vb2 queue ops
 *   zynqtag-hw.c     core programming through regmap (zynqtag/regs.h)
 *   zynqtag-model.c  register-level model of the core ("zynqtag,model")
 */
#ifndef ZYNQTAG_PRIV_H
#define ZYNQTAG_PRIV_H

#include <linux/atomic.h>
#include <linux/list.h>
#include <linux/mutex.h>
#include <linux/spinlock.h>
#include <linux/workqueue.h>
#include <media/v4l2-ctrls.h>
#include <media/v4l2-device.h>
#include <media/v4l2-fh.h>
#include <media/v4l2-mem2mem.h>
#include <media/videobuf2-v4l2.h>

#include <zynqtag/pixel.h>
#include <zynqtag/regs.h>
#include <linux/zynqtag.h>

#include "zynqtag-compat.h"

struct clk;
struct dentry;
struct gpio_desc;
struct regmap;
struct zt_model;

/* Largest bytesperline accepted: 16 bits of stride cover 2048 u16 pixels. */
#define ZT_MAX_BYTESPERLINE	65528u

/* One pixel format: how many planes and how many bytes per pixel each. */
struct zt_fmt {
	u32 fourcc;
	u8 num_planes;
	u8 bpp[ZYNQTAG_MAGTHETA_NUM_PLANES];
	u32 hw_planes;			/* ZT_REG_PLANES_* written by the core */
};

/* The format of one queue of a context. */
struct zt_q_data {
	struct v4l2_pix_format_mplane pix;
	const struct zt_fmt *fmt;
	u32 sequence;			/* next buffer's sequence number */
};

/* What differs between the real core and its model. */
struct zt_variant {
	bool model;
	/*
	 * Watchdog budget of one job: timeout_base_ms plus timeout_cycle_mul
	 * times the frame's pixel count in ap_clk cycles (the core moves one
	 * pixel per cycle) at the clock's rate, or, for the model (which
	 * computes on the CPU), timeout_per_mpix_ms per million pixels.
	 */
	unsigned int timeout_base_ms;
	unsigned int timeout_cycle_mul;
	unsigned int timeout_per_mpix_ms;
	bool reset_required;		/* a node without reset-gpios warns */
	bool check_rate;		/* ap_clk must run at the core's rate */
};

/* One register-programming job, filled by device_run. */
struct zt_job {
	u32 width, height;
	u32 src_stride, blur_stride, mag_stride, theta_stride;
	u32 planes;			/* ZT_REG_PLANES_* */
	u32 src_addr, blur_addr, mag_addr, theta_addr;
	struct zt_blur_coefs coefs;
};

/* Debug counters, read through debugfs. */
struct zt_stats {
	atomic_t jobs;			/* jobs started */
	atomic_t done;			/* jobs completed by ap_done */
	atomic_t timeouts;		/* jobs ended by the watchdog */
	atomic_t spurious;		/* interrupts with no status bit set */
	atomic_t stale;			/* ap_done with no job in flight */
	atomic_t resets;		/* reset pulses (probe and watchdog) */
	atomic_t budget_ms;		/* watchdog budget of the last job */
};

/**
 * struct zt_dev - one zynqtag core
 *
 * Allocated with kzalloc, not devm: open file handles outlive an unbind,
 * so it is freed from the video_device release callback (last close).
 * Everything tagged "bound" is only valid between probe and remove.
 */
struct zt_dev {
	struct v4l2_device v4l2_dev;
	struct video_device vfd;
	struct v4l2_m2m_dev *m2m_dev;
	struct device *dev;		/* the platform device, referenced */
	const struct zt_variant *variant;

	struct regmap *regmap;		/* bound: core's AXI-Lite registers */
	struct clk *clk;		/* bound: ap_clk, gated by runtime PM */
	struct gpio_desc *reset_gpio;	/* bound: optional ap_rst_n */
	struct zt_model *model;		/* bound: non-NULL for the model */
	int irq;
	u32 max_width, max_height;	/* synthesis maxima from the DT */
	unsigned long clk_rate;		/* ap_clk's rate at probe, Hz */
	u32 ident, version;		/* read from the core at probe */

	/*
	 * ctx_lock protects ctxs, the list of open contexts (zt_ctx.list),
	 * so that remove() and a dead core can error every queue.
	 */
	spinlock_t ctx_lock;
	struct list_head ctxs;

	/*
	 * irqlock protects curr_ctx and deadline: the job in flight, shared
	 * by device_run, the interrupt handler and the watchdog. Whoever
	 * takes curr_ctx (sets it to NULL) completes that job. It also
	 * protects each context's finishing count; finish_wq is woken when
	 * one drops.
	 */
	spinlock_t irqlock;
	struct zt_ctx *curr_ctx;
	unsigned long deadline;		/* jiffies at which the job times out */
	struct delayed_work watchdog;
	wait_queue_head_t finish_wq;

	/*
	 * pm_lock protects pm_users, the runtime-PM references of streaming
	 * queues, and unbound, set by remove(), after which no file handle
	 * may touch the hardware or runtime PM. A leaf lock: taken inside
	 * the contexts' queue locks.
	 */
	struct mutex pm_lock;
	unsigned int pm_users;
	bool unbound;

	/*
	 * Set once when the core stays busy after a timeout (no reset line,
	 * or a reset that does not bring it back): from then on no job is
	 * started, queues are errored and STREAMON fails with -EIO, until a
	 * rebind. Read locklessly, written under irqlock.
	 */
	bool dead;

	struct zt_stats stats;
	struct dentry *debugfs;		/* bound */
};

/*
 * One open file handle: its own formats, controls and m2m context, and its
 * own lock (vb_mutex: the two vb2 queues, the m2m context's q_lock and the
 * formats), so that a context waiting for its job in flight (STREAMOFF,
 * close) stalls no other context.
 */
struct zt_ctx {
	struct v4l2_fh fh;
	struct zt_dev *zt;
	struct mutex vb_mutex;		/* this context's lock, see above */
	struct list_head list;		/* in zt->ctxs, under zt->ctx_lock */
	struct v4l2_ctrl_handler hdl;
	u32 sigma_centi;		/* V4L2_CID_ZYNQTAG_BLUR_SIGMA */
	struct zt_q_data out;		/* OUTPUT: GREY frames in */
	struct zt_q_data cap;		/* CAPTURE: planes out */
	/*
	 * Jobs taken from curr_ctx whose v4l2_m2m_job_finish() has not
	 * returned yet: it reads the m2m context after waking release's
	 * wait, so release frees nothing until this is 0. Under zt->irqlock.
	 */
	unsigned int finishing;
};

/* One buffer: the m2m list entry and the bus address of each plane. */
struct zt_buffer {
	struct v4l2_m2m_buffer m2m;	/* embeds struct vb2_v4l2_buffer */
	u32 addr[ZYNQTAG_MAGTHETA_NUM_PLANES];	/* set by buf_prepare */
};

static inline struct zt_buffer *zt_to_buffer(struct vb2_v4l2_buffer *vbuf)
{
	return container_of(vbuf, struct zt_buffer, m2m.vb);
}

static inline struct zt_ctx *zt_fh_to_ctx(struct v4l2_fh *fh)
{
	return container_of(fh, struct zt_ctx, fh);
}

static inline struct zt_q_data *zt_q_data(struct zt_ctx *ctx,
					  enum v4l2_buf_type type)
{
	return V4L2_TYPE_IS_OUTPUT(type) ? &ctx->out : &ctx->cap;
}

/* zynqtag-core.c */
extern const struct zt_variant zt_variant_core;
extern const struct zt_variant zt_variant_model;

/* zynqtag-buf.c */
int zt_buf_queue_init(void *priv, struct vb2_queue *src_vq,
		      struct vb2_queue *dst_vq);

/* zynqtag-core.c */
void zt_mark_dead(struct zt_dev *zt, const char *why);

/* zynqtag-hw.c */
extern const struct regmap_config zt_hw_regmap_config;
void zt_hw_init(struct zt_dev *zt);
bool zt_hw_idle_atomic(struct zt_dev *zt);
bool zt_hw_wait_idle(struct zt_dev *zt, unsigned int timeout_ms);
void zt_hw_start(struct zt_dev *zt, const struct zt_job *job);
u32 zt_hw_irq_status(struct zt_dev *zt);
void zt_hw_irq_ack(struct zt_dev *zt, u32 status);
int zt_hw_reset(struct zt_dev *zt);
int zt_hw_check_ident(struct zt_dev *zt);
struct regmap *zt_hw_regmap_mmio(struct zt_dev *zt, void __iomem *base);

/* zynqtag-model.c */
struct zt_model *zt_model_create(struct zt_dev *zt, struct regmap **regmap);
void zt_model_reset(struct zt_model *model);
void zt_model_debugfs(struct zt_model *model, struct dentry *dir);

#endif /* ZYNQTAG_PRIV_H */
