// SPDX-License-Identifier: GPL-2.0
/*
 * zt-stress: guest-side stress and fault tests of the zynqtag driver, run
 * by the VM bench inside QEMU against the hardware model. Cross-built
 * static for armhf. Every frame it streams is checked against planes it
 * computes itself with include/zynqtag/pixel.h (the host separately
 * compares a v4l2-ctl pipeline with the library's CPU backend).
 *
 *   zt-stress check    DEV W H FMT SIGMA FRAMES   stream and verify
 *   zt-stress multi    DEV NCTX FRAMES            NCTX contexts at once
 *   zt-stress cycles   DEV N                      N streamon/streamoff cycles
 *   zt-stress closemid DEV N                      close with jobs in flight
 *   zt-stress hold     DEV READYFILE              stream until the device goes
 *   zt-stress fault    DEV DEBUGFS never|late|late-watchdog|spurious
 *   zt-stress noreset  DEV DEBUGFS late|dead   a node without reset-gpios:
 *                      a late completion after a timeout (stale, device
 *                      goes on) or a core that stays busy (device dead:
 *                      queues errored, STREAMON -EIO)
 *   zt-stress sleepers DEV N READYFILE  N contexts asleep in DQBUF; each
 *                      must wake with an error when the device is unbound
 *   zt-stress closestall DEV DEBUGFS    while one context's close waits for
 *                      its hung job, another context's ioctls do not wait
 *   zt-stress cachecost DEV W H N REPS  cost of cached (non-coherent)
 *                      CAPTURE planes: vb2's syncs and a CPU read, per frame
 * FMT is ZTMT or GREY. Exit status 0 on success; one line per failure.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <linux/videodev2.h>
#include <linux/zynqtag.h>
#include <zynqtag/pixel.h>

#define NBUF_MAX 4
#define DQ_TIMEOUT_MS 30000

static const char *prog = "zt-stress";
/* REQBUFS flags of CAPTURE (V4L2_MEMORY_FLAG_NON_COHERENT for cachecost) */
static unsigned int cap_mem_flags;

static void failf(const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	fprintf(stderr, "%s[%d]: FAIL: ", prog, getpid());
	vfprintf(stderr, fmt, ap);
	fputc('\n', stderr);
	va_end(ap);
}

static long now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec * 1000L + ts.tv_nsec / 1000000L;
}

/* ------------------------------------------------------------------ */
/* Reference planes, from pixel.h                                      */
/* ------------------------------------------------------------------ */

static void ref_planes(const uint8_t *src, int w, int h, unsigned sigma,
		       uint8_t *blur, uint16_t *mag, uint16_t *theta)
{
	struct zt_blur_coefs k;
	int16_t *v = malloc(sizeof(*v) * w * h);
	uint16_t *b = malloc(sizeof(*b) * w * h);
	int16_t t[ZT_BLUR_TAPS];
	int x, y, i;

	zt_blur_coefs_from_sigma(sigma, &k);
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			for (i = 0; i < ZT_BLUR_TAPS; i++)
				t[i] = zt_blur_pixel(src[zt_clamp_coord(y - 3 + i, h) * w + x]);
			v[y * w + x] = zt_blur_tap7(t, &k);
		}
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			for (i = 0; i < ZT_BLUR_TAPS; i++)
				t[i] = v[y * w + zt_clamp_coord(x - 3 + i, w)];
			b[y * w + x] = zt_blur_finish(zt_blur_tap7(t, &k));
		}
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			int16_t gx = zt_gradient(b[y * w + zt_clamp_coord(x + 1, w)],
						 b[y * w + zt_clamp_coord(x - 1, w)]);
			int16_t gy = zt_gradient(b[zt_clamp_coord(y + 1, h) * w + x],
						 b[zt_clamp_coord(y - 1, h) * w + x]);

			blur[y * w + x] = zt_blur_to_u8(b[y * w + x]);
			zt_polar(gx, gy, &mag[y * w + x], &theta[y * w + x]);
		}
	free(v);
	free(b);
}

/* A test frame: gradients, edges and noise, different per seed. */
static void make_frame(uint8_t *f, int w, int h, unsigned seed)
{
	uint32_t r = seed * 2654435761u + 1;
	int x, y;

	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			int v = ((x * 7 + y * 3 + (int)seed * 11) & 0xff) / 2;

			if (((x / 8) ^ (y / 8) ^ (int)seed) & 1)
				v += 100;
			r = r * 1103515245u + 12345u;
			v += (r >> 24) & 0x1f;
			f[y * w + x] = (uint8_t)(v > 255 ? 255 : v);
		}
}

/* ------------------------------------------------------------------ */
/* One m2m context                                                     */
/* ------------------------------------------------------------------ */

struct plane {
	void *p;
	size_t len;
};

struct zq {
	int fd;
	int w, h;
	uint32_t cap_fourcc;
	unsigned int sigma;
	int nbuf;
	uint32_t seq;			/* expected sequence of the next job */
	int cap_planes;
	uint32_t out_bpl, cap_bpl[2], out_size, cap_size[2];
	struct plane out[NBUF_MAX], cap[NBUF_MAX][2];
	uint8_t *frame, *rblur;
	uint16_t *rmag, *rtheta;
};

static int xioctl(int fd, unsigned long req, void *arg)
{
	int r;

	do
		r = ioctl(fd, req, arg);
	while (r < 0 && errno == EINTR);
	return r;
}

static int zq_open(struct zq *q, const char *dev, int w, int h,
		   uint32_t cap_fourcc, unsigned int sigma, int nbuf)
{
	struct v4l2_format f;
	struct v4l2_control ctrl = { V4L2_CID_ZYNQTAG_BLUR_SIGMA, (int)sigma };
	struct v4l2_requestbuffers rb;
	int i, p;

	memset(q, 0, sizeof(*q));
	q->w = w;
	q->h = h;
	q->cap_fourcc = cap_fourcc;
	q->sigma = sigma;
	q->nbuf = nbuf;
	q->fd = open(dev, O_RDWR);
	if (q->fd < 0) {
		failf("open %s: %s", dev, strerror(errno));
		return -1;
	}
	memset(&f, 0, sizeof(f));
	f.type = V4L2_BUF_TYPE_VIDEO_OUTPUT_MPLANE;
	f.fmt.pix_mp.width = w;
	f.fmt.pix_mp.height = h;
	f.fmt.pix_mp.pixelformat = V4L2_PIX_FMT_GREY;
	f.fmt.pix_mp.colorspace = V4L2_COLORSPACE_REC709;
	f.fmt.pix_mp.xfer_func = V4L2_XFER_FUNC_709;
	f.fmt.pix_mp.quantization = V4L2_QUANTIZATION_FULL_RANGE;
	if (xioctl(q->fd, VIDIOC_S_FMT, &f)) {
		failf("S_FMT out: %s", strerror(errno));
		return -1;
	}
	if ((int)f.fmt.pix_mp.width != w || (int)f.fmt.pix_mp.height != h) {
		failf("S_FMT out gave %ux%u", f.fmt.pix_mp.width, f.fmt.pix_mp.height);
		return -1;
	}
	q->out_bpl = f.fmt.pix_mp.plane_fmt[0].bytesperline;
	q->out_size = f.fmt.pix_mp.plane_fmt[0].sizeimage;

	memset(&f, 0, sizeof(f));
	f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE;
	f.fmt.pix_mp.width = w;
	f.fmt.pix_mp.height = h;
	f.fmt.pix_mp.pixelformat = cap_fourcc;
	if (xioctl(q->fd, VIDIOC_S_FMT, &f)) {
		failf("S_FMT cap: %s", strerror(errno));
		return -1;
	}
	/* colorimetry propagates from OUTPUT to CAPTURE (both formats) */
	if (f.fmt.pix_mp.colorspace != V4L2_COLORSPACE_REC709 ||
	    f.fmt.pix_mp.xfer_func != V4L2_XFER_FUNC_709 ||
	    f.fmt.pix_mp.quantization != V4L2_QUANTIZATION_FULL_RANGE) {
		failf("CAPTURE colorimetry %u/%u/%u wrong for %.4s", f.fmt.pix_mp.colorspace,
		      f.fmt.pix_mp.xfer_func, f.fmt.pix_mp.quantization,
		      (const char *)&cap_fourcc);
		return -1;
	}
	q->cap_planes = f.fmt.pix_mp.num_planes;
	for (p = 0; p < q->cap_planes; p++) {
		q->cap_bpl[p] = f.fmt.pix_mp.plane_fmt[p].bytesperline;
		q->cap_size[p] = f.fmt.pix_mp.plane_fmt[p].sizeimage;
	}
	if (xioctl(q->fd, VIDIOC_S_CTRL, &ctrl)) {
		failf("S_CTRL sigma: %s", strerror(errno));
		return -1;
	}

	for (i = 0; i < 2; i++) {
		int out = i == 0;
		int b;

		memset(&rb, 0, sizeof(rb));
		rb.count = nbuf;
		rb.type = out ? V4L2_BUF_TYPE_VIDEO_OUTPUT_MPLANE :
				V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE;
		rb.memory = V4L2_MEMORY_MMAP;
		rb.flags = out ? 0 : cap_mem_flags;
		if (xioctl(q->fd, VIDIOC_REQBUFS, &rb) || (int)rb.count < nbuf) {
			failf("REQBUFS: %s (%u)", strerror(errno), rb.count);
			return -1;
		}
		if (!out && (rb.flags & V4L2_MEMORY_FLAG_NON_COHERENT) != cap_mem_flags) {
			failf("REQBUFS(CAPTURE) flags %#x, asked %#x (caps %#x)", rb.flags,
			      cap_mem_flags, rb.capabilities);
			return -1;
		}
		for (b = 0; b < nbuf; b++) {
			struct v4l2_plane pl[VIDEO_MAX_PLANES];
			struct v4l2_buffer vb;

			memset(&vb, 0, sizeof(vb));
			memset(pl, 0, sizeof(pl));
			vb.type = rb.type;
			vb.memory = V4L2_MEMORY_MMAP;
			vb.index = b;
			vb.m.planes = pl;
			vb.length = VIDEO_MAX_PLANES;
			if (xioctl(q->fd, VIDIOC_QUERYBUF, &vb)) {
				failf("QUERYBUF: %s", strerror(errno));
				return -1;
			}
			for (p = 0; p < (int)vb.length; p++) {
				struct plane *dst = out ? &q->out[b] : &q->cap[b][p];

				dst->len = pl[p].length;
				dst->p = mmap(NULL, pl[p].length, PROT_READ | PROT_WRITE,
					      MAP_SHARED, q->fd, pl[p].m.mem_offset);
				if (dst->p == MAP_FAILED) {
					failf("mmap: %s", strerror(errno));
					return -1;
				}
			}
		}
	}
	q->frame = malloc(w * h);
	q->rblur = malloc(w * h);
	q->rmag = malloc(2 * w * h);
	q->rtheta = malloc(2 * w * h);
	return 0;
}

static void zq_close(struct zq *q)
{
	int b, p;

	for (b = 0; b < q->nbuf; b++) {
		if (q->out[b].p && q->out[b].p != MAP_FAILED)
			munmap(q->out[b].p, q->out[b].len);
		for (p = 0; p < 2; p++)
			if (q->cap[b][p].p && q->cap[b][p].p != MAP_FAILED)
				munmap(q->cap[b][p].p, q->cap[b][p].len);
	}
	if (q->fd >= 0)
		close(q->fd);
	free(q->frame);
	free(q->rblur);
	free(q->rmag);
	free(q->rtheta);
	q->fd = -1;
}

static int zq_stream(struct zq *q, int on)
{
	q->seq = 0;		/* STREAMON restarts the count */
	int types[2] = { V4L2_BUF_TYPE_VIDEO_OUTPUT_MPLANE,
			 V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE };
	int i;

	for (i = 0; i < 2; i++)
		if (xioctl(q->fd, on ? VIDIOC_STREAMON : VIDIOC_STREAMOFF, &types[i])) {
			failf("%s: %s", on ? "STREAMON" : "STREAMOFF", strerror(errno));
			return -1;
		}
	return 0;
}

static int zq_qbuf(struct zq *q, int out, int idx)
{
	struct v4l2_plane pl[VIDEO_MAX_PLANES];
	struct v4l2_buffer vb;
	int p;

	memset(&vb, 0, sizeof(vb));
	memset(pl, 0, sizeof(pl));
	vb.type = out ? V4L2_BUF_TYPE_VIDEO_OUTPUT_MPLANE :
			V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE;
	vb.memory = V4L2_MEMORY_MMAP;
	vb.index = idx;
	vb.m.planes = pl;
	vb.length = out ? 1 : q->cap_planes;
	if (out) {
		pl[0].bytesused = q->out_size;
		vb.field = V4L2_FIELD_NONE;
		vb.timestamp.tv_sec = idx + 1;
		vb.timestamp.tv_usec = 1000 * idx;
	} else {
		for (p = 0; p < q->cap_planes; p++)
			pl[p].bytesused = 0;
	}
	return xioctl(q->fd, VIDIOC_QBUF, &vb);
}

static int zq_dqbuf(struct zq *q, int out, struct v4l2_buffer *vb,
		    struct v4l2_plane *pl)
{
	memset(vb, 0, sizeof(*vb));
	memset(pl, 0, sizeof(*pl) * VIDEO_MAX_PLANES);
	vb->type = out ? V4L2_BUF_TYPE_VIDEO_OUTPUT_MPLANE :
			 V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE;
	vb->memory = V4L2_MEMORY_MMAP;
	vb->m.planes = pl;
	vb->length = VIDEO_MAX_PLANES;
	return xioctl(q->fd, VIDIOC_DQBUF, vb);
}

/* Compares the capture buffer idx with the reference planes. */
static int zq_verify(struct zq *q, int idx)
{
	int y, x;

	if (q->cap_fourcc == V4L2_PIX_FMT_GREY) {
		const uint8_t *b = q->cap[idx][0].p;

		for (y = 0; y < q->h; y++)
			if (memcmp(b + y * q->cap_bpl[0], q->rblur + y * q->w, q->w)) {
				failf("blur plane differs in line %d (%dx%d sigma %u)",
				      y, q->w, q->h, q->sigma);
				return -1;
			}
		return 0;
	}
	for (y = 0; y < q->h; y++) {
		const uint8_t *m = (const uint8_t *)q->cap[idx][0].p + y * q->cap_bpl[0];
		const uint8_t *t = (const uint8_t *)q->cap[idx][1].p + y * q->cap_bpl[1];

		for (x = 0; x < q->w; x++) {
			unsigned int mv = m[2 * x] | m[2 * x + 1] << 8;
			unsigned int tv = t[2 * x] | t[2 * x + 1] << 8;

			if (mv != q->rmag[y * q->w + x] || tv != q->rtheta[y * q->w + x]) {
				failf("(%d,%d) mag %u theta %u, want %u %u (%dx%d sigma %u)",
				      x, y, mv, tv, q->rmag[y * q->w + x],
				      q->rtheta[y * q->w + x], q->w, q->h, q->sigma);
				return -1;
			}
		}
	}
	return 0;
}

/*
 * One frame through buffer idx: 0 correct, 1 returned with ERROR,
 * -1 failure (wrong planes, ioctl error, timeout). errno_out gets the
 * errno of a failed ioctl.
 */
static int zq_frame(struct zq *q, int idx, unsigned int seed, int *errno_out)
{
	struct v4l2_plane pl[VIDEO_MAX_PLANES];
	struct v4l2_buffer vb;
	struct pollfd pfd = { q->fd, POLLIN, 0 };
	int y, err_cap, err_out, r;
	uint32_t seq_cap;

	make_frame(q->frame, q->w, q->h, seed);
	for (y = 0; y < q->h; y++)
		memcpy((uint8_t *)q->out[idx].p + y * q->out_bpl, q->frame + y * q->w, q->w);
	ref_planes(q->frame, q->w, q->h, q->sigma, q->rblur, q->rmag, q->rtheta);

	if (zq_qbuf(q, 0, idx) || zq_qbuf(q, 1, idx)) {
		if (errno_out)
			*errno_out = errno;
		failf("QBUF: %s", strerror(errno));
		return -1;
	}
	r = poll(&pfd, 1, DQ_TIMEOUT_MS);
	if (r <= 0) {
		failf("no frame within %d ms", DQ_TIMEOUT_MS);
		return -1;
	}
	if (zq_dqbuf(q, 0, &vb, pl)) {
		if (errno_out)
			*errno_out = errno;
		failf("DQBUF cap: %s", strerror(errno));
		return -1;
	}
	err_cap = !!(vb.flags & V4L2_BUF_FLAG_ERROR);
	seq_cap = vb.sequence;
	if (!err_cap) {
		if (vb.timestamp.tv_sec != idx + 1 || vb.timestamp.tv_usec != 1000 * idx) {
			failf("timestamp not copied: %ld.%06ld", (long)vb.timestamp.tv_sec,
			      (long)vb.timestamp.tv_usec);
			return -1;
		}
		if (vb.field != V4L2_FIELD_NONE) {
			failf("field %u", vb.field);
			return -1;
		}
	}
	if (zq_dqbuf(q, 1, &vb, pl)) {
		if (errno_out)
			*errno_out = errno;
		failf("DQBUF out: %s", strerror(errno));
		return -1;
	}
	err_out = !!(vb.flags & V4L2_BUF_FLAG_ERROR);
	/* one job: both buffers carry the same sequence number */
	if (vb.sequence != seq_cap || seq_cap != q->seq) {
		failf("sequence out %u cap %u, want %u", vb.sequence, seq_cap, q->seq);
		return -1;
	}
	q->seq++;
	if (err_cap != err_out) {
		failf("only one buffer of the job flagged ERROR");
		return -1;
	}
	if (err_cap)
		return 1;
	return zq_verify(q, idx) ? -1 : 0;
}

/* ------------------------------------------------------------------ */
/* Modes                                                               */
/* ------------------------------------------------------------------ */

static uint32_t parse_fmt(const char *s)
{
	return strcmp(s, "GREY") ? V4L2_PIX_FMT_ZT_MAGTHETA : V4L2_PIX_FMT_GREY;
}

static int run_check(const char *dev, int w, int h, uint32_t fmt,
		     unsigned int sigma, int frames)
{
	struct zq q;
	int i, ret = 0;

	if (zq_open(&q, dev, w, h, fmt, sigma, 2) || zq_stream(&q, 1)) {
		zq_close(&q);
		return 1;
	}
	for (i = 0; i < frames && !ret; i++)
		if (zq_frame(&q, i % 2, i, NULL))
			ret = 1;
	if (zq_stream(&q, 0))
		ret = 1;
	zq_close(&q);
	return ret;
}

static int run_multi(const char *dev, int nctx, int frames)
{
	static const struct {
		int w, h;
		const char *fmt;
		unsigned int sigma;
	} cfg[] = {
		{ 64, 48, "ZTMT", 80 }, { 48, 64, "GREY", 150 },
		{ 96, 32, "ZTMT", 0 }, { 17, 19, "ZTMT", 200 },
		{ 80, 40, "GREY", 40 }, { 33, 65, "ZTMT", 120 },
		{ 128, 16, "ZTMT", 80 }, { 16, 128, "GREY", 80 },
	};
	int i, st, fails = 0;
	pid_t pid;

	for (i = 0; i < nctx; i++) {
		pid = fork();
		if (pid == 0) {
			int c = i % 8;

			exit(run_check(dev, cfg[c].w, cfg[c].h, parse_fmt(cfg[c].fmt),
				       cfg[c].sigma, frames));
		}
		if (pid < 0) {
			failf("fork: %s", strerror(errno));
			return 1;
		}
	}
	while ((pid = wait(&st)) > 0)
		if (!WIFEXITED(st) || WEXITSTATUS(st))
			fails++;
	if (fails)
		failf("%d of %d contexts failed", fails, nctx);
	return !!fails;
}

static int run_cycles(const char *dev, int n)
{
	struct zq q;
	int i, ret = 0;

	if (zq_open(&q, dev, 32, 24, V4L2_PIX_FMT_ZT_MAGTHETA, 80, 2)) {
		zq_close(&q);
		return 1;
	}
	for (i = 0; i < n && !ret; i++) {
		if (zq_stream(&q, 1))
			ret = 1;
		/* a frame in every cycle, on alternating buffers */
		else if (zq_frame(&q, i % 2, i, NULL))
			ret = 1;
		if (zq_stream(&q, 0))
			ret = 1;
	}
	if (ret)
		failf("cycle %d of %d", i, n);
	zq_close(&q);
	return ret;
}

static int run_closemid(const char *dev, int n)
{
	int i, b;

	for (i = 0; i < n; i++) {
		struct zq q;

		if (zq_open(&q, dev, 160, 120, V4L2_PIX_FMT_ZT_MAGTHETA, 80, 4) ||
		    zq_stream(&q, 1)) {
			zq_close(&q);
			return 1;
		}
		for (b = 0; b < 4; b++)
			if (zq_qbuf(&q, 0, b) || zq_qbuf(&q, 1, b)) {
				failf("QBUF: %s", strerror(errno));
				zq_close(&q);
				return 1;
			}
		/* jobs queued and one running: close without STREAMOFF */
		usleep((i % 5) * 7000);
		zq_close(&q);
	}
	return 0;
}

static int run_hold(const char *dev, const char *ready)
{
	struct zq q;
	int i, r, err = 0;

	if (zq_open(&q, dev, 64, 48, V4L2_PIX_FMT_ZT_MAGTHETA, 80, 2) ||
	    zq_stream(&q, 1)) {
		zq_close(&q);
		return 1;
	}
	for (i = 0;; i++) {
		r = zq_frame(&q, i % 2, i, &err);
		if (r < 0)
			break;
		if (i == 0) {
			int fd = open(ready, O_CREAT | O_WRONLY, 0644);

			if (fd >= 0)
				close(fd);
		}
		if (i > 100000)
			break;
	}
	/*
	 * The device went away under us: the first failure is EIO (remove()
	 * errors the queues to wake waiters) or ENODEV (already unregistered);
	 * once it is unregistered every ioctl fails with ENODEV.
	 */
	printf("hold: stopped after %d frames, errno %d (%s)\n", i, err,
	       strerror(err));
	if (err != ENODEV && err != EIO) {
		zq_close(&q);
		return 1;
	}
	for (i = 0; i < 100; i++) {
		struct v4l2_capability cap;

		if (xioctl(q.fd, VIDIOC_QUERYCAP, &cap) && errno == ENODEV)
			break;
		usleep(50000);
	}
	printf("hold: QUERYCAP %s after %d ms\n", i < 100 ? "ENODEV" : "still answering",
	       i * 50);
	zq_close(&q);
	return i < 100 ? 0 : 1;
}

static int write_file(const char *dir, const char *name, const char *val)
{
	char path[512];
	int fd, n;

	snprintf(path, sizeof(path), "%s/%s", dir, name);
	fd = open(path, O_WRONLY);
	if (fd < 0) {
		failf("open %s: %s", path, strerror(errno));
		return -1;
	}
	n = write(fd, val, strlen(val));
	close(fd);
	if (n != (int)strlen(val)) {
		failf("write %s: %s", path, strerror(errno));
		return -1;
	}
	return 0;
}

static int read_stat(const char *dir, const char *key)
{
	char path[512], line[128];
	int v = -1, val;
	FILE *f;

	snprintf(path, sizeof(path), "%s/stats", dir);
	f = fopen(path, "r");
	if (!f)
		return -1;
	while (fgets(line, sizeof(line), f)) {
		char k[64];

		if (sscanf(line, "%63s %d", k, &val) == 2 && !strcmp(k, key))
			v = val;
	}
	fclose(f);
	return v;
}

static int run_fault(const char *dev, const char *dbg, const char *kind)
{
	struct zq q;
	int r, ret = 0, t0, s0;
	long start, took;

	if (zq_open(&q, dev, 64, 48, V4L2_PIX_FMT_ZT_MAGTHETA, 80, 2) ||
	    zq_stream(&q, 1)) {
		zq_close(&q);
		return 1;
	}
	t0 = read_stat(dbg, "timeouts");
	s0 = read_stat(dbg, "spurious");
	if (t0 < 0 || s0 < 0) {
		failf("cannot read %s/stats", dbg);
		ret = 1;
		goto out;
	}
	if (!strcmp(kind, "never")) {
		/* the model swallows the job: the watchdog must end it */
		if (write_file(dbg, "never_finish", "1"))
			goto fail;
		start = now_ms();
		r = zq_frame(&q, 0, 1, NULL);
		took = now_ms() - start;
		if (r != 1) {
			failf("never: job not returned as ERROR (%d)", r);
			goto fail;
		}
		if (read_stat(dbg, "timeouts") != t0 + 1) {
			failf("never: timeouts not counted");
			goto fail;
		}
		printf("fault never: ERROR after %ld ms, watchdog counted\n", took);
	} else if (!strcmp(kind, "late")) {
		/* late but within the watchdog: a correct frame, late */
		if (write_file(dbg, "finish_late_ms", "400"))
			goto fail;
		start = now_ms();
		r = zq_frame(&q, 0, 2, NULL);
		took = now_ms() - start;
		write_file(dbg, "finish_late_ms", "0");
		if (r != 0 || took < 400) {
			failf("late: result %d after %ld ms", r, took);
			goto fail;
		}
		printf("fault late: correct frame after %ld ms\n", took);
	} else if (!strcmp(kind, "late-watchdog")) {
		/* later than the watchdog (set to 300 ms): ERROR, then reset */
		if (write_file("/sys/module/zynqtag/parameters", "watchdog_ms", "300") ||
		    write_file(dbg, "finish_late_ms", "3000"))
			goto fail;
		r = zq_frame(&q, 0, 3, NULL);
		write_file(dbg, "finish_late_ms", "0");
		write_file("/sys/module/zynqtag/parameters", "watchdog_ms", "0");
		if (r != 1 || read_stat(dbg, "timeouts") != t0 + 1) {
			failf("late-watchdog: result %d, timeouts %d -> %d", r, t0,
			      read_stat(dbg, "timeouts"));
			goto fail;
		}
		printf("fault late-watchdog: ERROR, watchdog counted\n");
	} else if (!strcmp(kind, "spurious")) {
		int i, s1;

		for (i = 0; i < 5; i++) {
			if (write_file(dbg, "spurious_irq", "1"))
				goto fail;
			usleep(20000);
		}
		/* and one while a job runs */
		if (write_file(dbg, "finish_late_ms", "200"))
			goto fail;
		if (zq_qbuf(&q, 0, 1) || zq_qbuf(&q, 1, 1))
			goto fail;
		usleep(50000);
		write_file(dbg, "spurious_irq", "1");
		{
			struct v4l2_plane pl[VIDEO_MAX_PLANES];
			struct v4l2_buffer vb;
			struct pollfd pfd = { q.fd, POLLIN, 0 };

			if (poll(&pfd, 1, DQ_TIMEOUT_MS) <= 0 ||
			    zq_dqbuf(&q, 0, &vb, pl) || (vb.flags & V4L2_BUF_FLAG_ERROR) ||
			    zq_dqbuf(&q, 1, &vb, pl)) {
				failf("spurious: job during spurious irq failed");
				write_file(dbg, "finish_late_ms", "0");
				goto fail;
			}
			q.seq++;
		}
		write_file(dbg, "finish_late_ms", "0");
		s1 = read_stat(dbg, "spurious");
		if (s1 < s0 + 1) {
			failf("spurious: not counted (%d -> %d)", s0, s1);
			goto fail;
		}
		printf("fault spurious: %d spurious interrupts counted and ignored\n", s1 - s0);
	} else {
		failf("unknown fault %s", kind);
		goto fail;
	}
	/* the device keeps working: correct frames afterwards */
	for (r = 0; r < 3; r++)
		if (zq_frame(&q, r % 2, 10 + r, NULL)) {
			failf("%s: wrong frame after the fault", kind);
			goto fail;
		}
	goto out;
fail:
	ret = 1;
out:
	zq_stream(&q, 0);
	zq_close(&q);
	return ret;
}

/* A node without reset-gpios: nothing can reset the core. */
static int run_noreset(const char *dev, const char *dbg, const char *kind)
{
	const char *par = "/sys/module/zynqtag/parameters";
	struct zq q;
	int r, ret = 1, t0, st0, err = 0, type;

	if (zq_open(&q, dev, 64, 48, V4L2_PIX_FMT_ZT_MAGTHETA, 80, 2) ||
	    zq_stream(&q, 1)) {
		zq_close(&q);
		return 1;
	}
	t0 = read_stat(dbg, "timeouts");
	st0 = read_stat(dbg, "stale");
	if (t0 < 0 || st0 < 0 || read_stat(dbg, "reset_line") != 0) {
		failf("%s/stats: not a node without a reset line", dbg);
		goto out;
	}
	if (write_file(par, "watchdog_ms", "300"))
		goto out;
	if (!strcmp(kind, "late")) {
		/*
		 * Times out at 300 ms, finishes at 450 ms, within the driver's
		 * wait for idle: ERROR, one stale completion, and the next
		 * jobs are correct (a start on the still-busy core would be
		 * latched, and the late ap_done would complete it unwritten).
		 */
		if (write_file(dbg, "finish_late_ms", "450"))
			goto out;
		r = zq_frame(&q, 0, 4, NULL);
		write_file(dbg, "finish_late_ms", "0");
		if (r != 1) {
			failf("late: result %d, want ERROR", r);
			goto out;
		}
		for (r = 0; r < 3; r++)
			if (zq_frame(&q, (r + 1) % 2, 20 + r, NULL)) {
				failf("late: wrong frame %d after the late completion", r);
				goto out;
			}
		if (read_stat(dbg, "timeouts") != t0 + 1 ||
		    read_stat(dbg, "stale") != st0 + 1 ||
		    read_stat(dbg, "dead") != 0) {
			failf("late: timeouts %d -> %d, stale %d -> %d, dead %d", t0,
			      read_stat(dbg, "timeouts"), st0, read_stat(dbg, "stale"),
			      read_stat(dbg, "dead"));
			goto out;
		}
		printf("noreset late: ERROR, 1 stale completion, then correct frames\n");
		ret = 0;
	} else if (!strcmp(kind, "dead")) {
		/* never finishes: after the timeout and the wait, dead */
		if (write_file(dbg, "never_finish", "1"))
			goto out;
		r = zq_frame(&q, 0, 5, &err);
		if (!(r == 1 || (r < 0 && err == EIO))) {
			failf("dead: result %d errno %d, want ERROR or EIO", r, err);
			goto out;
		}
		if (read_stat(dbg, "dead") != 1) {
			failf("dead: the device is not marked dead");
			goto out;
		}
		/* errored queue: QBUF fails with EIO */
		if (!zq_qbuf(&q, 0, 1) || errno != EIO) {
			failf("dead: QBUF gave %s, want EIO", strerror(errno));
			goto out;
		}
		if (zq_stream(&q, 0))
			goto out;
		type = V4L2_BUF_TYPE_VIDEO_OUTPUT_MPLANE;
		if (!xioctl(q.fd, VIDIOC_STREAMON, &type) || errno != EIO) {
			failf("dead: STREAMON gave %s, want EIO", strerror(errno));
			goto out;
		}
		printf("noreset dead: ERROR, dead, QBUF and STREAMON fail with EIO\n");
		ret = 0;
	} else {
		failf("unknown noreset test %s", kind);
	}
out:
	write_file(par, "watchdog_ms", "0");
	zq_stream(&q, 0);
	zq_close(&q);
	return ret;
}

/*
 * N contexts, each streaming with one CAPTURE buffer queued and no OUTPUT
 * buffer, so no job ever runs, asleep in a blocking DQBUF. The unbind must
 * wake each one with an error (EIO from the errored queue, or ENODEV).
 */
static int run_sleepers(const char *dev, int n, const char *ready)
{
	int i, st, fails = 0, pipefd[2];
	pid_t pid;
	char c;

	if (pipe(pipefd))
		return 1;
	for (i = 0; i < n; i++) {
		pid = fork();
		if (pid < 0) {
			failf("fork: %s", strerror(errno));
			return 1;
		}
		if (pid == 0) {
			struct v4l2_plane pl[VIDEO_MAX_PLANES];
			struct v4l2_buffer vb;
			struct zq q;
			long t;

			close(pipefd[0]);
			/* a CAPTURE buffer and no OUTPUT one: no job */
			if (zq_open(&q, dev, 32, 24, V4L2_PIX_FMT_ZT_MAGTHETA, 80, 2) ||
			    zq_stream(&q, 1) || zq_qbuf(&q, 0, 0)) {
				failf("sleeper %d: set-up", i);
				exit(1);
			}
			if (write(pipefd[1], "r", 1) != 1)
				exit(1);
			t = now_ms();
			if (!zq_dqbuf(&q, 0, &vb, pl)) {
				failf("sleeper %d: DQBUF returned a buffer", i);
				exit(1);
			}
			if (errno != EIO && errno != ENODEV) {
				failf("sleeper %d: DQBUF woke with %s", i, strerror(errno));
				exit(1);
			}
			printf("sleeper %d: woke after %ld ms with %s\n", i, now_ms() - t,
			       strerror(errno));
			zq_close(&q);
			exit(0);
		}
	}
	close(pipefd[1]);
	for (i = 0; i < n; i++)
		if (read(pipefd[0], &c, 1) != 1) {
			failf("a sleeper died before sleeping");
			return 1;
		}
	usleep(200000);		/* into the DQBUF wait */
	i = open(ready, O_CREAT | O_WRONLY, 0644);
	if (i >= 0)
		close(i);
	while ((pid = wait(&st)) > 0)
		if (!WIFEXITED(st) || WEXITSTATUS(st))
			fails++;
	if (fails)
		failf("%d of %d sleepers failed", fails, n);
	return !!fails;
}

/*
 * Context A's job hangs (never_finish; the model's watchdog budget is
 * seconds) and A closes, which waits for that job. Meanwhile context B's
 * format and buffer ioctls must not wait for A: each one's lock is its
 * own. B cannot run a job meanwhile (one core), so only ioctls are timed.
 */
static int run_closestall(const char *dev, const char *dbg)
{
	struct v4l2_capability cap;
	struct v4l2_format f;
	struct zq a, b;
	long t0, worst = 0, t;
	int i, ret = 1, st;
	pid_t pid;

	if (zq_open(&b, dev, 48, 32, V4L2_PIX_FMT_GREY, 80, 2)) {
		zq_close(&b);
		return 1;
	}
	if (write_file(dbg, "never_finish", "1"))
		goto out;
	pid = fork();
	if (pid == 0) {
		if (zq_open(&a, dev, 64, 48, V4L2_PIX_FMT_ZT_MAGTHETA, 80, 2) ||
		    zq_stream(&a, 1) || zq_qbuf(&a, 0, 0) || zq_qbuf(&a, 1, 0))
			exit(1);
		usleep(100000);		/* the job is in the core */
		t = now_ms();
		zq_close(&a);		/* waits for the watchdog */
		printf("closestall: A's close took %ld ms\n", now_ms() - t);
		exit(0);
	}
	usleep(300000);			/* A is closing now */
	t0 = now_ms();
	for (i = 0; i < 20; i++) {
		t = now_ms();
		memset(&f, 0, sizeof(f));
		f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE;
		if (xioctl(b.fd, VIDIOC_G_FMT, &f)) {
			failf("closestall: G_FMT: %s", strerror(errno));
			goto out;
		}
		if (xioctl(b.fd, VIDIOC_QUERYCAP, &cap)) {
			failf("closestall: QUERYCAP: %s", strerror(errno));
			goto out;
		}
		/* a queue ioctl: B's own queue lock */
		if (zq_stream(&b, 1) || zq_stream(&b, 0)) {
			failf("closestall: STREAMON/OFF on B");
			goto out;
		}
		if (now_ms() - t > worst)
			worst = now_ms() - t;
		usleep(20000);
	}
	if (waitpid(pid, &st, 0) != pid || !WIFEXITED(st) || WEXITSTATUS(st)) {
		failf("closestall: context A failed");
		goto out;
	}
	if (read_stat(dbg, "timeouts") < 1) {
		failf("closestall: A's job did not hang");
		goto out;
	}
	if (worst > 500) {
		failf("closestall: B's ioctls waited %ld ms for A's close", worst);
		goto out;
	}
	printf("closestall: B's slowest ioctl %ld ms over %ld ms of A closing\n", worst,
	       now_ms() - t0);
	/* B works afterwards */
	if (zq_stream(&b, 1) || zq_frame(&b, 0, 7, NULL))
		goto out;
	ret = 0;
out:
	write_file(dbg, "never_finish", "0");
	zq_stream(&b, 0);
	zq_close(&b);
	return ret;
}

static long now_us(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec * 1000000L + ts.tv_nsec / 1000L;
}

/*
 * The cost of CPU-cached CAPTURE planes: per frame, the time of the
 * CAPTURE QBUF (vb2's clean for the device) and DQBUF (its invalidate for
 * the CPU), and of one CPU pass over both planes, with coherent and with
 * non-coherent buffers, each the minimum over REPS runs of N frames, the
 * two modes interleaved. Every frame is also checked.
 */
struct cost {
	long qbuf, dqbuf, read;
};

static int cost_run(const char *dev, int w, int h, int n, unsigned int flags,
		    struct cost *c)
{
	struct v4l2_plane pl[VIDEO_MAX_PLANES];
	struct v4l2_buffer vb;
	struct zq q;
	int i, p, ret = 1;
	long t, sum = 0;

	cap_mem_flags = flags;
	if (zq_open(&q, dev, w, h, V4L2_PIX_FMT_ZT_MAGTHETA, 80, 2) || zq_stream(&q, 1))
		goto out;
	memset(c, 0, sizeof(*c));
	for (i = 0; i < n; i++) {
		struct pollfd pfd = { q.fd, POLLIN, 0 };
		int idx = i % 2;

		make_frame(q.frame, w, h, i);
		for (p = 0; p < h; p++)
			memcpy((uint8_t *)q.out[idx].p + p * q.out_bpl, q.frame + p * w, w);
		if (zq_qbuf(&q, 1, idx))
			goto out;
		t = now_us();
		if (zq_qbuf(&q, 0, idx))
			goto out;
		c->qbuf += now_us() - t;
		if (poll(&pfd, 1, DQ_TIMEOUT_MS) <= 0)
			goto out;
		t = now_us();
		if (zq_dqbuf(&q, 0, &vb, pl) || (vb.flags & V4L2_BUF_FLAG_ERROR))
			goto out;
		c->dqbuf += now_us() - t;
		t = now_us();
		for (p = 0; p < 2; p++) {
			const uint32_t *v = q.cap[idx][p].p;
			size_t k, words = q.cap_size[p] / 4;

			for (k = 0; k < words; k++)
				sum += v[k];
		}
		c->read += now_us() - t;
		if (zq_dqbuf(&q, 1, &vb, pl))
			goto out;
		/* the bytes are right, cached or not */
		ref_planes(q.frame, w, h, 80, q.rblur, q.rmag, q.rtheta);
		if (zq_verify(&q, idx))
			goto out;
	}
	c->qbuf /= n;
	c->dqbuf /= n;
	c->read /= n;
	ret = sum == -1;	/* keep the reads */
out:
	zq_stream(&q, 0);
	zq_close(&q);
	cap_mem_flags = 0;
	return ret;
}

static int run_cachecost(const char *dev, int w, int h, int n, int reps)
{
	struct cost best[2], c;
	int r, m;

	for (m = 0; m < 2; m++)
		best[m].qbuf = best[m].dqbuf = best[m].read = 0x7fffffffL;
	for (r = 0; r < reps; r++)
		for (m = 0; m < 2; m++) {
			if (cost_run(dev, w, h, n, m ? V4L2_MEMORY_FLAG_NON_COHERENT : 0, &c)) {
				failf("cachecost: %s run failed", m ? "non-coherent" : "coherent");
				return 1;
			}
			if (c.qbuf < best[m].qbuf)
				best[m].qbuf = c.qbuf;
			if (c.dqbuf < best[m].dqbuf)
				best[m].dqbuf = c.dqbuf;
			if (c.read < best[m].read)
				best[m].read = c.read;
		}
	printf("cachecost %dx%d ZTMT (%d bytes of planes), min of %d runs x %d frames, us per frame:\n",
	       w, h, 4 * w * h, reps, n);
	for (m = 0; m < 2; m++)
		printf("  %-12s QBUF(CAPTURE) %5ld  DQBUF(CAPTURE) %5ld  CPU read of the planes %6ld\n",
		       m ? "non-coherent" : "coherent", best[m].qbuf, best[m].dqbuf, best[m].read);
	printf("  sync cost (QBUF+DQBUF) non-coherent/coherent: %.2f; read non-coherent/coherent: %.2f\n",
	       (double)(best[1].qbuf + best[1].dqbuf) / (double)(best[0].qbuf + best[0].dqbuf + 1),
	       (double)best[1].read / (double)(best[0].read + 1));
	return 0;
}

int main(int argc, char **argv)
{
	if (argc >= 8 && !strcmp(argv[1], "check"))
		return run_check(argv[2], atoi(argv[3]), atoi(argv[4]), parse_fmt(argv[5]),
				 atoi(argv[6]), atoi(argv[7]));
	if (argc >= 5 && !strcmp(argv[1], "multi"))
		return run_multi(argv[2], atoi(argv[3]), atoi(argv[4]));
	if (argc >= 4 && !strcmp(argv[1], "cycles"))
		return run_cycles(argv[2], atoi(argv[3]));
	if (argc >= 4 && !strcmp(argv[1], "closemid"))
		return run_closemid(argv[2], atoi(argv[3]));
	if (argc >= 4 && !strcmp(argv[1], "hold"))
		return run_hold(argv[2], argv[3]);
	if (argc >= 5 && !strcmp(argv[1], "fault"))
		return run_fault(argv[2], argv[3], argv[4]);
	if (argc >= 5 && !strcmp(argv[1], "noreset"))
		return run_noreset(argv[2], argv[3], argv[4]);
	if (argc >= 5 && !strcmp(argv[1], "sleepers"))
		return run_sleepers(argv[2], atoi(argv[3]), argv[4]);
	if (argc >= 4 && !strcmp(argv[1], "closestall"))
		return run_closestall(argv[2], argv[3]);
	if (argc >= 7 && !strcmp(argv[1], "cachecost"))
		return run_cachecost(argv[2], atoi(argv[3]), atoi(argv[4]), atoi(argv[5]),
				     atoi(argv[6]));
	fprintf(stderr, "usage: see the head of tests/vm/zt-stress.c\n");
	return 2;
}
