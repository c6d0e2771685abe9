/* The C API (zynqtag.h) compiled as C: CPU backend, sync and pipelined, the
 * error reporting of bad arguments. Exits non-zero on the first failure. */
#include <zynqtag/zynqtag.h>

#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CHECK(cond)                                                            \
	do {                                                                   \
		if (!(cond)) {                                                 \
			fprintf(stderr, "%s:%d: CHECK failed: %s (last error: %s)\n", \
				__FILE__, __LINE__, #cond, zt_last_error());   \
			exit(1);                                               \
		}                                                              \
	} while (0)

enum { W = 96, H = 64 };

int main(void)
{
	static uint8_t frame[H][W];
	static uint8_t blur[H][W];
	static uint16_t mag[H][W], theta[H][W];
	zt_accel_config cfg;
	zt_accel *acc = NULL;
	zt_planes_out out;
	zt_output *o = NULL;
	zt_planes p;
	zt_accel_stats st;
	int x, y, i;

	for (y = 0; y < H; y++)
		for (x = 0; x < W; x++)
			frame[y][x] = (uint8_t)((x * 5) ^ (y * 3));

	zt_accel_config_init(&cfg);
	cfg.backend = ZT_BACKEND_CPU;
	cfg.width = W;
	cfg.height = H;
	CHECK(zt_accel_open(&cfg, &acc) == ZT_OK);
	CHECK(zt_accel_backend(acc) == ZT_BACKEND_CPU);
	CHECK(strcmp(zt_accel_description(acc), "cpu") == 0);

	zt_planes_out_init(&out);
	out.blur = &blur[0][0];
	out.blur_stride = W;
	out.mag = &mag[0][0];
	out.mag_stride = 2 * W;
	out.theta = &theta[0][0];
	out.theta_stride = 2 * W;
	CHECK(zt_accel_process(acc, &frame[0][0], W, &out) == ZT_OK);

	/* pipelined: same planes as the synchronous call */
	for (i = 0; i < 2; i++)
		CHECK(zt_accel_queue(acc, &frame[0][0], W, 40 + i) == ZT_OK);
	CHECK(zt_accel_queue(acc, &frame[0][0], W, 99) == ZT_ERR_DEVICE); /* no free slot */
	CHECK(strstr(zt_last_error(), "slots") != NULL);
	{
		struct pollfd pfd = { zt_accel_poll_fd(acc), POLLIN, 0 };
		CHECK(poll(&pfd, 1, 5000) == 1);
	}
	for (i = 0; i < 2; i++) {
		CHECK(zt_accel_dequeue(acc, -1, &o) == ZT_OK);
		CHECK(zt_output_cookie(o) == (uint64_t)(40 + i));
		zt_planes_init(&p);
		CHECK(zt_output_planes(o, &p) == ZT_OK);
		CHECK(p.width == W && p.height == H);
		CHECK(zt_output_fd(o, ZT_PLANE_MAG) == -1);
		for (y = 0; y < H; y++) {
			CHECK(memcmp((const uint8_t *)p.blur + y * p.blur_stride, blur[y], W) == 0);
			CHECK(memcmp((const uint8_t *)p.mag + y * p.mag_stride, mag[y], 2 * W) == 0);
			CHECK(memcmp((const uint8_t *)p.theta + y * p.theta_stride, theta[y], 2 * W) == 0);
		}
		zt_output_release(o);
	}
	CHECK(zt_accel_dequeue(acc, 0, &o) == ZT_ERR_TIMEOUT);

	/* bad arguments: clear status and message, no crash */
	CHECK(zt_accel_process(acc, &frame[0][0], W - 1, &out) == ZT_ERR_INVALID);
	CHECK(strstr(zt_last_error(), "stride") != NULL);
	CHECK(zt_accel_queue_dmabuf(acc, 12345, 0, W, 1) == ZT_ERR_DEVICE);
	CHECK(strstr(zt_last_error(), "fstat") != NULL && zt_last_errno() == 9 /* EBADF */);
	CHECK(zt_accel_process(NULL, &frame[0][0], W, &out) == ZT_ERR_INVALID);

	zt_accel_stats_init(&st);
	CHECK(zt_accel_stats_get(acc, &st) == ZT_OK);
	CHECK(st.frames == 3 && st.copied_inputs == 2);
	zt_accel_close(acc);

	zt_accel_config_init(&cfg);
	cfg.width = 4;
	CHECK(zt_accel_open(&cfg, &acc) == ZT_ERR_INVALID && acc == NULL);
	printf("PASS: C API (%s)\n", zt_status_str(ZT_OK));
	return 0;
}
