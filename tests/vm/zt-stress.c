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
	/* colorimetry propagates from OUTPUT to CAPTURE */
	if (f.fmt.pix_mp.colorspace != V4L2_COLORSPACE_REC709 ||
	    f.fmt.pix_mp.xfer_func != V4L2_XFER_FUNC_709 ||
	    f.fmt.pix_mp.quantization != V4L2_QUANTIZATION_FULL_RANGE) {
		failf("CAPTURE colorimetry %u/%u/%u not OUTPUT's", f.fmt.pix_mp.colorspace,
		      f.fmt.pix_mp.xfer_func, f.fmt.pix_mp.quantization);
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
		if (xioctl(q->fd, VIDIOC_REQBUFS, &rb) || (int)rb.count < nbuf) {
			failf("REQBUFS: %s (%u)", strerror(errno), rb.count);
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
	/* the device went away under us: an ioctl must fail with ENODEV */
	printf("hold: stopped after %d frames, errno %d (%s)\n", i, err,
	       strerror(err));
	zq_stream(&q, 0);
	zq_close(&q);
	return err == ENODEV ? 0 : 1;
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
	fprintf(stderr, "usage: see the head of tests/vm/zt-stress.c\n");
	return 2;
}
