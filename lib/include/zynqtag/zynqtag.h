/*
 * libzynqtag's stable C API for flight software written in C: the
 * accelerator (FPGA core through the zynqtag V4L2 driver, or the CPU), the
 * AprilTag detector, and tag and bundle poses. The same code as the C++ API
 * (zynqtag/accel.hpp, detector.hpp, pose.hpp) underneath.
 *
 * Every call that can fail returns a zt_status (0 = ZT_OK, negative = error)
 * and leaves a message naming the device, the ioctl and errno (or the bad
 * argument) in zt_last_error() (per thread). No call aborts or throws.
 *
 * ABI: every struct starts with its size (struct_size). The zt_*_init
 * functions (inline, here in the header) set it to the size the caller was
 * compiled with and fill in the defaults. Fields are only ever appended:
 *   - a struct given to the library that is smaller (an older caller) has
 *     its missing fields defaulted; one that is larger (a newer caller) is
 *     accepted when the fields this library does not know are zero, else
 *     refused (ZT_ERR_INVALID);
 *   - a struct the library fills in is filled up to the caller's size;
 *   - results the library owns (zt_detection) carry the library's size, so a
 *     caller checks struct_size before reading a field newer than itself.
 */
#ifndef ZYNQTAG_ZYNQTAG_H
#define ZYNQTAG_ZYNQTAG_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <zynqtag/export.h>

#ifdef __cplusplus
extern "C" {
#endif

#define ZT_API_VERSION 2

typedef enum zt_status {
    ZT_OK = 0,
    ZT_ERR_INVALID = -1, /* bad argument (size, stride, fd, state) */
    ZT_ERR_DEVICE = -2,  /* an ioctl or system call failed; zt_last_errno() */
    ZT_ERR_IO = -3,      /* file I/O */
    ZT_ERR_TIMEOUT = -4, /* a wait ran out of time */
    ZT_ERR_NOMEM = -5,
    ZT_ERR_INTERNAL = -6
} zt_status;

typedef enum zt_backend { ZT_BACKEND_AUTO = 0, ZT_BACKEND_V4L2 = 1, ZT_BACKEND_CPU = 2 } zt_backend;

/* Plane bits for zt_accel_config.planes and zt_output_fd(). */
#define ZT_PLANE_BLUR 1u
#define ZT_PLANE_MAG 2u
#define ZT_PLANE_THETA 4u
#define ZT_PLANES_ALL 7u

typedef struct zt_accel_config {
    size_t struct_size;  /* sizeof(zt_accel_config), set by zt_accel_config_init */
    zt_backend backend;  /* default ZT_BACKEND_AUTO */
    const char* device;  /* "/dev/videoN", or NULL: find the zynqtag node */
    int width, height;   /* default 640 x 480 */
    ptrdiff_t in_stride; /* bytes per input line, 0: device's choice */
    int sigma_centi;     /* blur sigma in 1/100 pixel, default 80 */
    unsigned planes;     /* ZT_PLANE_* bits, default ZT_PLANES_ALL */
    int in_flight;       /* pipelined frames, default 2 */
    int timeout_ms;      /* every wait, default 2000 */
} zt_accel_config;

/* Views of computed planes; a plane not computed has data NULL. */
typedef struct zt_planes {
    size_t struct_size;
    const uint8_t* blur;
    ptrdiff_t blur_stride; /* bytes */
    const uint16_t* mag;   /* Q9.4 */
    ptrdiff_t mag_stride;
    const uint16_t* theta; /* 65536 == 2 pi */
    ptrdiff_t theta_stride;
    int width, height;
} zt_planes;

/* Where zt_accel_process writes; NULL planes are skipped. */
typedef struct zt_planes_out {
    size_t struct_size;
    uint8_t* blur;
    ptrdiff_t blur_stride;
    uint16_t* mag;
    ptrdiff_t mag_stride;
    uint16_t* theta;
    ptrdiff_t theta_stride;
} zt_planes_out;

typedef struct zt_accel_stats {
    size_t struct_size;
    uint64_t frames;
    uint64_t copied_inputs;
    uint64_t zero_copy_inputs;
    uint64_t import_fallbacks;
    uint64_t frame_errors;
    uint64_t import_cache_misses;
} zt_accel_stats;

typedef struct zt_accel zt_accel;
typedef struct zt_output zt_output;

static inline void zt_accel_config_init(zt_accel_config* c) {
    memset(c, 0, sizeof *c);
    c->struct_size = sizeof *c;
    c->backend = ZT_BACKEND_AUTO;
    c->width = 640;
    c->height = 480;
    c->sigma_centi = 80;
    c->planes = ZT_PLANES_ALL;
    c->in_flight = 2;
    c->timeout_ms = 2000;
}
static inline void zt_planes_init(zt_planes* p) {
    memset(p, 0, sizeof *p);
    p->struct_size = sizeof *p;
}
static inline void zt_planes_out_init(zt_planes_out* p) {
    memset(p, 0, sizeof *p);
    p->struct_size = sizeof *p;
}
static inline void zt_accel_stats_init(zt_accel_stats* s) {
    memset(s, 0, sizeof *s);
    s->struct_size = sizeof *s;
}

ZT_EXPORT zt_status zt_accel_open(const zt_accel_config* config, zt_accel** accel);
ZT_EXPORT void zt_accel_close(zt_accel* accel); /* releases outputs still held */
/* Which backend runs and why (valid until close). */
ZT_EXPORT const char* zt_accel_description(const zt_accel* accel);
ZT_EXPORT zt_backend zt_accel_backend(const zt_accel* accel);

/* Synchronous: one frame in (stride in bytes), planes out. */
ZT_EXPORT zt_status zt_accel_process(zt_accel* accel, const uint8_t* frame, ptrdiff_t stride,
                                     const zt_planes_out* out);

/* Pipelined. A memory frame is copied before return; a dmabuf must stay
 * valid until its output is dequeued. */
ZT_EXPORT zt_status zt_accel_queue(zt_accel* accel, const uint8_t* frame, ptrdiff_t stride,
                                   uint64_t cookie);
ZT_EXPORT zt_status zt_accel_queue_dmabuf(zt_accel* accel, int fd, size_t offset, ptrdiff_t stride,
                                          uint64_t cookie);
/* ZT_ERR_TIMEOUT when no frame is done within timeout_ms (0: poll, <0: the
 * config's timeout); *out stays valid until zt_output_release. */
ZT_EXPORT zt_status zt_accel_dequeue(zt_accel* accel, int timeout_ms, zt_output** out);
ZT_EXPORT int zt_accel_poll_fd(const zt_accel* accel); /* POLLIN: dequeue may succeed */
ZT_EXPORT zt_status zt_accel_stats_get(const zt_accel* accel, zt_accel_stats* stats);

ZT_EXPORT zt_status zt_output_planes(const zt_output* out, zt_planes* planes);
ZT_EXPORT int zt_output_fd(const zt_output* out, unsigned plane); /* dmabuf fd or -1 */
ZT_EXPORT uint64_t zt_output_cookie(const zt_output* out);
ZT_EXPORT void zt_output_release(zt_output* out);

/* ---- Detection ------------------------------------------------------------
 *
 *   zt_detector_config c;  zt_detector_config_init(&c);  c.threads = 2;
 *   zt_detector* d;        zt_detector_create(&c, &d);
 *   int n;                 zt_detector_detect(d, gray, w, h, stride, &n);
 *   for (i = 0; i < n; i++) use(zt_detector_get(d, i));   // valid until the next detect
 *   zt_detector_destroy(d);
 *
 * One detector per thread. After the first frame of a size, detection makes
 * no heap allocation. Parameters as DetectorParams (detector.hpp). */
typedef struct zt_detector_config {
    size_t struct_size;
    const char* families;     /* comma-separated family names; NULL: "tag36h11" */
    double sigma;             /* blur of the planes the detector makes itself, 0..2, default 0.8 */
    int threads;              /* worker threads, default 1 */
    int max_hamming;          /* bits corrected, 0..3, default 2 */
    double decode_sharpening; /* default 0.25 */
    double min_margin;        /* detections with a lower decision margin are dropped, default 0 */
} zt_detector_config;

/* One detection: apriltag 3's corner order and pixel convention. */
typedef struct zt_detection {
    size_t struct_size; /* the library's sizeof(zt_detection) */
    const char* family; /* lives as long as the detector */
    int id;
    int hamming;
    float margin;
    double center[2];
    double corners[4][2];
    double H[9]; /* tag (-1..1) to image, row-major */
} zt_detection;

typedef struct zt_detector zt_detector;

static inline void zt_detector_config_init(zt_detector_config* c) {
    memset(c, 0, sizeof *c);
    c->struct_size = sizeof *c;
    c->families = NULL;
    c->sigma = 0.8;
    c->threads = 1;
    c->max_hamming = 2;
    c->decode_sharpening = 0.25;
    c->min_margin = 0;
}
ZT_EXPORT zt_status zt_detector_create(const zt_detector_config* config, zt_detector** detector);
ZT_EXPORT void zt_detector_destroy(zt_detector* detector);
/* Detects on an 8-bit gray frame (the CPU makes the planes); *count detections. */
ZT_EXPORT zt_status zt_detector_detect(zt_detector* d, const uint8_t* gray, int width, int height,
                                       ptrdiff_t stride, int* count);
/* Detects on planes made elsewhere (zt_output_planes of the accelerator);
 * gray (may be NULL: the blurred plane is used) is the frame they came from.
 * mag and theta must be present. */
ZT_EXPORT zt_status zt_detector_detect_planes(zt_detector* d, const uint8_t* gray,
                                              ptrdiff_t gray_stride, const zt_planes* planes,
                                              int* count);
/* Detection i of the last call (NULL when out of range); borrowed until the
 * next detect or destroy. */
ZT_EXPORT const zt_detection* zt_detector_get(const zt_detector* d, int i);

/* ---- Pose ---------------------------------------------------------------------
 *
 * Frames (pose.hpp): camera x right, y down, z forward; tag x right, y down as
 * printed, z into the tag; X_cam = R X + t. */
typedef struct zt_camera {
    size_t struct_size;
    double fx, fy, cx, cy;     /* pixels, OpenCV's convention */
    double k1, k2, p1, p2, k3; /* OpenCV's distortion, default 0 */
    int width, height;         /* image size, 0: unknown (no bounds check) */
} zt_camera;

typedef struct zt_pose {
    size_t struct_size;
    double R[9];   /* row-major, object to camera */
    double t[3];   /* metres */
    double error;  /* RMS reprojection error, pixels */
    int alt_valid; /* the other planar minimum exists */
    double alt_R[9];
    double alt_t[3];
    double alt_error;
    /* 6 x 6 row-major over (w, t): w a rotation vector left-multiplying R */
    double covariance[36];
} zt_pose;

typedef struct zt_bundle zt_bundle;

static inline void zt_camera_init(zt_camera* c) {
    memset(c, 0, sizeof *c);
    c->struct_size = sizeof *c;
}
static inline void zt_pose_init(zt_pose* p) {
    memset(p, 0, sizeof *p);
    p->struct_size = sizeof *p;
}
/* A square tag of tag_size metres (across the black border). */
ZT_EXPORT zt_status zt_pose_estimate(const zt_camera* camera, const zt_detection* detection,
                                     double tag_size, zt_pose* pose);
/* Bundle layout (pose.hpp): one tag per line, FAMILY ID SIZE X Y Z [RX RY RZ]. */
ZT_EXPORT zt_status zt_bundle_load(const char* path, zt_bundle** bundle);
ZT_EXPORT zt_status zt_bundle_parse(const char* text, zt_bundle** bundle);
ZT_EXPORT void zt_bundle_destroy(zt_bundle* bundle);
/* One pose of the bundle frame from every detection of its tags among the n
 * given; *tags_used (may be NULL) says how many. ZT_ERR_INVALID when none is
 * in the bundle. */
ZT_EXPORT zt_status zt_pose_estimate_bundle(const zt_camera* camera, const zt_bundle* bundle,
                                            const zt_detection* const* detections, int n,
                                            zt_pose* pose, int* tags_used);

/* The last error of this thread: message and errno (0 if none). */
ZT_EXPORT const char* zt_last_error(void);
ZT_EXPORT int zt_last_errno(void);
ZT_EXPORT const char* zt_status_str(zt_status status);

#ifdef __cplusplus
}
#endif

#endif /* ZYNQTAG_ZYNQTAG_H */
