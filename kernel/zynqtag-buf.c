// SPDX-License-Identifier: GPL-2.0
/*
 * zynqtag: videobuf2 queue ops.
 *
 * Buffers come from videobuf2-dma-contig: MMAP (allocated physically
 * contiguous for the core's AXI master), DMABUF import (only contiguous
 * buffers map; others fail at QBUF) and EXPBUF export.
 *
 * Cache maintenance for the non-coherent HP port is done by the DMA API
 * inside vb2-dma-contig, never by this driver: the node has no
 * dma-coherent property, so by default MMAP buffers are coherent
 * allocations, mapped uncached (write-combined) for the CPU, and imported
 * DMABUFs are synced by dma_buf_map_attachment for each job. A CPU that
 * reads the planes a lot (the detector reads up to 16 MB per frame) can
 * ask for cached MMAP buffers instead: allow_cache_hints lets REQBUFS and
 * CREATE_BUFS take V4L2_MEMORY_FLAG_NON_COHERENT, and vb2-dma-contig then
 * allocates non-coherent memory and syncs it around every QBUF/DQBUF
 * (clean for the device before, invalidate for the CPU after), unless
 * the buffer is queued with V4L2_BUF_FLAG_NO_CACHE_CLEAN or
 * V4L2_BUF_FLAG_NO_CACHE_INVALIDATE.
 */

#include <linux/pm_runtime.h>
#include <media/videobuf2-dma-contig.h>

#include "zynqtag.h"

static int zt_buf_queue_setup(struct vb2_queue *vq, unsigned int *nbuffers,
			      unsigned int *nplanes, unsigned int sizes[],
			      struct device *alloc_devs[])
{
	struct zt_ctx *ctx = vb2_get_drv_priv(vq);
	struct zt_q_data *q = zt_q_data(ctx, vq->type);
	unsigned int np = q->fmt->num_planes;
	unsigned int p;

	if (*nplanes) {
		/* VIDIOC_CREATE_BUFS: check the sizes asked for */
		if (*nplanes != np)
			return -EINVAL;
		for (p = 0; p < np; p++)
			if (sizes[p] < q->pix.plane_fmt[p].sizeimage)
				return -EINVAL;
		return 0;
	}
	*nplanes = np;
	for (p = 0; p < np; p++)
		sizes[p] = q->pix.plane_fmt[p].sizeimage;
	return 0;
}

static int zt_buf_out_validate(struct vb2_buffer *vb)
{
	struct vb2_v4l2_buffer *vbuf = to_vb2_v4l2_buffer(vb);

	if (vbuf->field == V4L2_FIELD_ANY)
		vbuf->field = V4L2_FIELD_NONE;
	return vbuf->field == V4L2_FIELD_NONE ? 0 : -EINVAL;
}

/*
 * Checks that each plane is large enough and that the address the core
 * gets is 8-byte aligned and 32-bit (the AXI master's limits), and keeps
 * that address for device_run.
 */
static int zt_buf_prepare(struct vb2_buffer *vb)
{
	struct zt_ctx *ctx = vb2_get_drv_priv(vb->vb2_queue);
	struct zt_buffer *buf = zt_to_buffer(to_vb2_v4l2_buffer(vb));
	struct zt_q_data *q = zt_q_data(ctx, vb->vb2_queue->type);
	bool out = V4L2_TYPE_IS_OUTPUT(vb->vb2_queue->type);
	unsigned int p;

	for (p = 0; p < q->fmt->num_planes; p++) {
		u32 need = q->pix.plane_fmt[p].sizeimage;
		/* only OUTPUT planes carry a user data_offset */
		u32 off = out ? vb->planes[p].data_offset : 0;
		u64 addr = (u64)vb2_dma_contig_plane_dma_addr(vb, p) + off;

		if (vb2_plane_size(vb, p) < need ||
		    vb2_plane_size(vb, p) - need < off) {
			dev_dbg(ctx->zt->dev, "plane %u: %lu bytes, need %u + %u\n",
				p, vb2_plane_size(vb, p), need, off);
			return -EINVAL;
		}
		if (!IS_ALIGNED(addr, ZT_HW_ALIGN) || addr + need > SZ_4G) {
			dev_dbg(ctx->zt->dev, "plane %u: bus address %#llx unusable\n",
				p, addr);
			return -EINVAL;
		}
		buf->addr[p] = (u32)addr;
		if (!out)
			vb2_set_plane_payload(vb, p, need);
	}
	return 0;
}

static void zt_buf_queue(struct vb2_buffer *vb)
{
	struct zt_ctx *ctx = vb2_get_drv_priv(vb->vb2_queue);

	v4l2_m2m_buf_queue(ctx->fh.m2m_ctx, to_vb2_v4l2_buffer(vb));
}

static void zt_buf_return_all(struct zt_ctx *ctx, struct vb2_queue *vq,
			      enum vb2_buffer_state state)
{
	struct vb2_v4l2_buffer *vbuf;

	for (;;) {
		if (V4L2_TYPE_IS_OUTPUT(vq->type))
			vbuf = v4l2_m2m_src_buf_remove(ctx->fh.m2m_ctx);
		else
			vbuf = v4l2_m2m_dst_buf_remove(ctx->fh.m2m_ctx);
		if (!vbuf)
			break;
		v4l2_m2m_buf_done(vbuf, state);
	}
}

/*
 * Each streaming queue holds a runtime-PM reference, so the core's clock
 * is enabled while any context streams. Called with the context's
 * vb_mutex held; takes pm_lock. A dead core streams no more (-EIO).
 */
static int zt_buf_start_streaming(struct vb2_queue *vq, unsigned int count)
{
	struct zt_ctx *ctx = vb2_get_drv_priv(vq);
	struct zt_dev *zt = ctx->zt;
	int ret;

	zt_q_data(ctx, vq->type)->sequence = 0;
	mutex_lock(&zt->pm_lock);
	if (zt->unbound) {
		ret = -ENODEV;
	} else if (READ_ONCE(zt->dead)) {
		ret = -EIO;
	} else {
		ret = pm_runtime_resume_and_get(zt->dev);
		if (!ret)
			zt->pm_users++;
	}
	mutex_unlock(&zt->pm_lock);
	if (ret)
		zt_buf_return_all(ctx, vq, VB2_BUF_STATE_QUEUED);
	return ret;
}

/*
 * The m2m core has already waited for this context's job in flight
 * (v4l2_m2m_streamoff and v4l2_m2m_ctx_release cancel it first).
 */
static void zt_buf_stop_streaming(struct vb2_queue *vq)
{
	struct zt_ctx *ctx = vb2_get_drv_priv(vq);
	struct zt_dev *zt = ctx->zt;

	zt_buf_return_all(ctx, vq, VB2_BUF_STATE_ERROR);
	mutex_lock(&zt->pm_lock);
	/* after an unbind, remove() has dropped every reference already */
	if (!zt->unbound && zt->pm_users) {
		zt->pm_users--;
		pm_runtime_mark_last_busy(zt->dev);
		pm_runtime_put_autosuspend(zt->dev);
	}
	mutex_unlock(&zt->pm_lock);
}

static const struct vb2_ops zt_buf_qops = {
	.queue_setup = zt_buf_queue_setup,
	.buf_out_validate = zt_buf_out_validate,
	.buf_prepare = zt_buf_prepare,
	.buf_queue = zt_buf_queue,
	.start_streaming = zt_buf_start_streaming,
	.stop_streaming = zt_buf_stop_streaming,
#if ZT_NEED_VB2_WAIT_OPS
	.wait_prepare = vb2_ops_wait_prepare,
	.wait_finish = vb2_ops_wait_finish,
#endif
};

static int zt_buf_init_one(struct zt_ctx *ctx, struct vb2_queue *vq,
			   enum v4l2_buf_type type)
{
	vq->type = type;
	vq->io_modes = VB2_MMAP | VB2_DMABUF;
	vq->drv_priv = ctx;
	vq->buf_struct_size = sizeof(struct zt_buffer);
	vq->ops = &zt_buf_qops;
	vq->mem_ops = &vb2_dma_contig_memops;
	/* OUTPUT timestamps are copied to CAPTURE by buf_copy_metadata */
	vq->timestamp_flags = V4L2_BUF_FLAG_TIMESTAMP_COPY;
	/* V4L2_MEMORY_FLAG_NON_COHERENT and the NO_CACHE_* buffer flags */
	vq->allow_cache_hints = 1;
	vq->lock = &ctx->vb_mutex;
	vq->dev = ctx->zt->dev;
	return vb2_queue_init(vq);
}

/* m2m queue_init callback: the two queues of one context. */
int zt_buf_queue_init(void *priv, struct vb2_queue *src_vq,
		      struct vb2_queue *dst_vq)
{
	struct zt_ctx *ctx = priv;
	int ret;

	ret = zt_buf_init_one(ctx, src_vq, V4L2_BUF_TYPE_VIDEO_OUTPUT_MPLANE);
	if (ret)
		return ret;
	return zt_buf_init_one(ctx, dst_vq, V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE);
}
