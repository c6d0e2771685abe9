/* The C API from an installed libzynqtag. */
#include <stdio.h>
#include <string.h>

#include <zynqtag/zynqtag.h>

enum { W = 320, H = 240 };

int main(void)
{
	static uint8_t frame[H][W];
	static uint16_t mag[H][W], theta[H][W];
	zt_accel_config cfg;
	zt_accel* acc;
	zt_planes_out out;
	int x, y;

	for (y = 0; y < H; y++)
		for (x = 0; x < W; x++)
			frame[y][x] = (uint8_t)(x + y);
	zt_accel_config_init(&cfg);
	cfg.width = W;
	cfg.height = H;
	if (zt_accel_open(&cfg, &acc) != ZT_OK) {
		printf("FAIL: %s\n", zt_last_error());
		return 1;
	}
	zt_planes_out_init(&out);
	out.mag = &mag[0][0];
	out.mag_stride = sizeof mag[0];
	out.theta = &theta[0][0];
	out.theta_stride = sizeof theta[0];
	if (zt_accel_process(acc, &frame[0][0], W, &out) != ZT_OK) {
		printf("FAIL: %s\n", zt_last_error());
		return 1;
	}
	/* a ramp x + y: gradient (1, 1) * 16 in Q9.4 inside, theta 45 degrees */
	printf("%s: mag %u theta %u\n", zt_accel_description(acc), mag[H / 2][W / 2],
	       theta[H / 2][W / 2]);
	zt_accel_close(acc);
	/* 45 degrees = 8192; the core's theta is within 0.1 degree (18 units) */
	if (theta[H / 2][W / 2] < 8192 - 18 || theta[H / 2][W / 2] > 8192 + 18) {
		printf("FAIL: theta of a 45 degree ramp is not 8192 +- 18\n");
		return 1;
	}
	printf("PASS\n");
	return 0;
}
