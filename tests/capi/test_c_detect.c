/* The detection and pose C API (zynqtag.h) compiled as C, on a scene rendered
 * by zynqtag-render (run_c_detect.sh passes the image and the truth):
 *   test_c_detect SCENE.pgm BUNDLE.txt fx,fy,cx,cy  ID SIZE CX CY TX TY TZ  ID SIZE ...
 * Checks: detection on the gray frame and on the accelerator's planes (CPU
 * backend) finds the tags at the truth's centres (0.1 px); each tag's pose and
 * the bundle's pose match the truth (1 mm + 0.2 %); results are borrowed
 * (zt_detector_get past the count is NULL); the struct_size rules: a smaller
 * (older) config gets the defaults for its missing fields, a larger one with
 * unknown non-zero fields is refused, a zero size names the init function;
 * errors come back as status codes with messages. Exits 1 on a failure. */
#include <zynqtag/zynqtag.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures;
#define CHECK(cond)                                                                      \
	do {                                                                             \
		if (!(cond)) {                                                           \
			fprintf(stderr, "%s:%d: CHECK failed: %s (last error: %s)\n", __FILE__, \
				__LINE__, #cond, zt_last_error());                       \
			failures++;                                                      \
		}                                                                        \
	} while (0)

static uint8_t* read_pgm(const char* path, int* w, int* h)
{
	FILE* f = fopen(path, "rb");
	int maxv;
	uint8_t* p;
	if (!f || fscanf(f, "P5 %d %d %d", w, h, &maxv) != 3 || maxv != 255 || fgetc(f) == EOF)
		return NULL;
	p = malloc((size_t)*w * (size_t)*h);
	if (!p || fread(p, 1, (size_t)*w * (size_t)*h, f) != (size_t)*w * (size_t)*h)
		return NULL;
	fclose(f);
	return p;
}

struct truth {
	int id;
	double size, cx, cy, t[3];
};

static const zt_detection* find(const zt_detector* d, int n, int id)
{
	int i;
	for (i = 0; i < n; i++)
		if (zt_detector_get(d, i)->id == id)
			return zt_detector_get(d, i);
	return NULL;
}

static int close_t(const double* a, const double* b)
{
	double e = 0, n = 0;
	int k;
	for (k = 0; k < 3; k++) {
		e += (a[k] - b[k]) * (a[k] - b[k]);
		n += b[k] * b[k];
	}
	return sqrt(e) < 0.001 + 0.002 * sqrt(n);
}

int main(int argc, char** argv)
{
	struct truth tr[8];
	int ntr = 0, w, h, n = 0, i, used = 0;
	uint8_t* img;
	zt_detector_config dc;
	zt_detector* det = NULL;
	zt_camera cam;
	zt_pose pose;
	zt_bundle* bundle = NULL;
	const zt_detection* seen[8];

	if (argc < 11 || (argc - 4) % 7 != 0) {
		fprintf(stderr, "usage: test_c_detect SCENE.pgm BUNDLE fx,fy,cx,cy (ID SIZE CX CY TX TY TZ)...\n");
		return 2;
	}
	img = read_pgm(argv[1], &w, &h);
	if (!img) {
		fprintf(stderr, "cannot read %s\n", argv[1]);
		return 1;
	}
	zt_camera_init(&cam);
	if (sscanf(argv[3], "%lf,%lf,%lf,%lf", &cam.fx, &cam.fy, &cam.cx, &cam.cy) != 4)
		return 2;
	cam.width = w;
	cam.height = h;
	for (i = 4; i + 7 <= argc && ntr < 8; i += 7, ntr++) {
		tr[ntr].id = atoi(argv[i]);
		tr[ntr].size = atof(argv[i + 1]);
		tr[ntr].cx = atof(argv[i + 2]);
		tr[ntr].cy = atof(argv[i + 3]);
		tr[ntr].t[0] = atof(argv[i + 4]);
		tr[ntr].t[1] = atof(argv[i + 5]);
		tr[ntr].t[2] = atof(argv[i + 6]);
	}

	/* detection on the gray frame, two threads */
	zt_detector_config_init(&dc);
	dc.threads = 2;
	CHECK(zt_detector_create(&dc, &det) == ZT_OK);
	CHECK(zt_detector_detect(det, img, w, h, w, &n) == ZT_OK);
	CHECK(n == ntr);
	CHECK(zt_detector_get(det, n) == NULL && zt_detector_get(det, -1) == NULL);
	for (i = 0; i < ntr; i++) {
		const zt_detection* d = find(det, n, tr[i].id);
		CHECK(d != NULL);
		if (!d)
			continue;
		CHECK(d->struct_size == sizeof(zt_detection) && strcmp(d->family, "tag36h11") == 0);
		CHECK(fabs(d->center[0] - tr[i].cx) < 0.1 && fabs(d->center[1] - tr[i].cy) < 0.1);
		zt_pose_init(&pose);
		CHECK(zt_pose_estimate(&cam, d, tr[i].size, &pose) == ZT_OK);
		CHECK(close_t(pose.t, tr[i].t));
		CHECK(pose.error < 0.2 && pose.covariance[0] > 0);
		printf("tag %d: t = (%.4f, %.4f, %.4f), truth (%.4f, %.4f, %.4f), error %.3f px\n", tr[i].id,
		       pose.t[0], pose.t[1], pose.t[2], tr[i].t[0], tr[i].t[1], tr[i].t[2], pose.error);
		seen[i] = d;
		if (i == 0) {
			/* an older, smaller zt_pose: filled up to its size, nothing beyond */
			union {
				zt_pose p;
				unsigned char b[sizeof(zt_pose)];
			} small;
			const size_t sz = offsetof(zt_pose, alt_valid);
			memset(&small, 0xAB, sizeof small);
			small.p.struct_size = sz;
			CHECK(zt_pose_estimate(&cam, d, tr[i].size, &small.p) == ZT_OK);
			CHECK(small.p.struct_size == sz && close_t(small.p.t, tr[i].t));
			CHECK(small.b[sz] == 0xAB && small.b[sizeof small - 1] == 0xAB);
		}
	}

	/* the bundle (the first tag is its origin) */
	CHECK(zt_bundle_load(argv[2], &bundle) == ZT_OK);
	zt_pose_init(&pose);
	CHECK(zt_pose_estimate_bundle(&cam, bundle, seen, ntr, &pose, &used) == ZT_OK);
	CHECK(used == ntr && close_t(pose.t, tr[0].t));
	printf("bundle: %d tags, t = (%.4f, %.4f, %.4f), error %.3f px\n", used, pose.t[0], pose.t[1],
	       pose.t[2], pose.error);
	CHECK(zt_pose_estimate_bundle(&cam, bundle, seen, 0, &pose, &used) == ZT_ERR_INVALID);
	zt_bundle_destroy(bundle);
	CHECK(zt_bundle_parse("tag36h11 1 banana 0 0 0\n", &bundle) == ZT_ERR_INVALID && bundle == NULL);
	CHECK(strstr(zt_last_error(), "banana") != NULL || strstr(zt_last_error(), "line 1") != NULL);

	/* struct_size: an older, smaller config: its missing fields get the
	 * defaults (min_margin beyond its size would drop every tag) */
	{
		zt_detector* old = NULL;
		int m = 0;
		zt_detector_config_init(&dc);
		dc.struct_size = offsetof(zt_detector_config, min_margin);
		dc.min_margin = 1e9;
		CHECK(zt_detector_create(&dc, &old) == ZT_OK);
		CHECK(zt_detector_detect(old, img, w, h, w, &m) == ZT_OK && m == ntr);
		zt_detector_destroy(old);
	}

	/* detection on the accelerator's planes: the same tags */
	{
		zt_accel_config ac;
		zt_accel* acc = NULL;
		zt_output* o = NULL;
		zt_planes p;
		int m = 0;
		zt_accel_config_init(&ac);
		ac.backend = ZT_BACKEND_CPU;
		ac.width = w;
		ac.height = h;
		CHECK(zt_accel_open(&ac, &acc) == ZT_OK);
		CHECK(zt_accel_queue(acc, img, w, 1) == ZT_OK);
		CHECK(zt_accel_dequeue(acc, -1, &o) == ZT_OK);
		zt_planes_init(&p);
		CHECK(zt_output_planes(o, &p) == ZT_OK);
		CHECK(zt_detector_detect_planes(det, img, w, &p, &m) == ZT_OK);
		CHECK(m == ntr);
		for (i = 0; i < ntr; i++) {
			const zt_detection* d = find(det, m, tr[i].id);
			CHECK(d && fabs(d->center[0] - tr[i].cx) < 0.1 && fabs(d->center[1] - tr[i].cy) < 0.1);
		}
		p.mag = NULL;
		CHECK(zt_detector_detect_planes(det, img, w, &p, &m) == ZT_ERR_INVALID && m == 0);
		CHECK(strstr(zt_last_error(), "mag and theta") != NULL);
		zt_output_release(o);
		zt_accel_close(acc);
	}

	/* results are borrowed until the next call: an empty frame leaves none */
	memset(img, 128, (size_t)w * (size_t)h);
	CHECK(zt_detector_detect(det, img, w, h, w, &n) == ZT_OK && n == 0);
	CHECK(zt_detector_get(det, 0) == NULL);
	CHECK(zt_detector_detect(det, img, w, h, w - 1, &n) == ZT_ERR_INVALID);
	CHECK(strstr(zt_last_error(), "stride") != NULL);
	zt_detector_destroy(det);

	/* a larger one: zero extra bytes are fine, others are refused */
	{
		struct {
			zt_detector_config c;
			double newer_field;
		} big;
		memset(&big, 0, sizeof big);
		zt_detector_config_init(&big.c);
		big.c.struct_size = sizeof big;
		CHECK(zt_detector_create(&big.c, &det) == ZT_OK);
		zt_detector_destroy(det);
		big.newer_field = 1;
		CHECK(zt_detector_create(&big.c, &det) == ZT_ERR_INVALID && det == NULL);
		CHECK(strstr(zt_last_error(), "does not know") != NULL);
	}
	zt_detector_config_init(&dc);
	dc.struct_size = 0;
	CHECK(zt_detector_create(&dc, &det) == ZT_ERR_INVALID);
	CHECK(strstr(zt_last_error(), "zt_detector_config_init") != NULL);
	zt_detector_config_init(&dc);
	dc.families = "tag36h11,tag99h1";
	CHECK(zt_detector_create(&dc, &det) == ZT_ERR_INVALID && det == NULL);
	CHECK(strstr(zt_last_error(), "tag99h1") != NULL);
	CHECK(zt_detector_create(NULL, &det) == ZT_ERR_INVALID);
	free(img);
	if (failures) {
		printf("FAIL: %d check(s)\n", failures);
		return 1;
	}
	printf("PASS: detection and pose C API\n");
	return 0;
}
