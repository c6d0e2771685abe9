/*
 * libzynqtag's stable C API: the accelerator (FPGA core through the zynqtag
 * V4L2 driver, or the CPU) for flight software written in C. The same code
 * as the C++ API (zynqtag/accel.hpp) underneath.
 *
 * Every call that can fail returns a zt_status (0 = ZT_OK, negative = error)
 * and leaves a message naming the device, the ioctl and errno in
 * zt_last_error() (per thread). No call aborts or throws.
 *
 * ABI: structs passed in carry their size (struct_size, set by the *_init
 * functions) so fields can be appended in later versions.
 */
#ifndef ZYNQTAG_ZYNQTAG_H
#define ZYNQTAG_ZYNQTAG_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define ZT_API_VERSION 1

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

void zt_accel_config_init(zt_accel_config* config);
zt_status zt_accel_open(const zt_accel_config* config, zt_accel** accel);
void zt_accel_close(zt_accel* accel); /* releases outputs still held */
/* Which backend runs and why (valid until close). */
const char* zt_accel_description(const zt_accel* accel);
zt_backend zt_accel_backend(const zt_accel* accel);

/* Synchronous: one frame in (stride in bytes), planes out. */
zt_status zt_accel_process(zt_accel* accel, const uint8_t* frame, ptrdiff_t stride,
                           const zt_planes_out* out);

/* Pipelined. A memory frame is copied before return; a dmabuf must stay
 * valid until its output is dequeued. */
zt_status zt_accel_queue(zt_accel* accel, const uint8_t* frame, ptrdiff_t stride, uint64_t cookie);
zt_status zt_accel_queue_dmabuf(zt_accel* accel, int fd, size_t offset, ptrdiff_t stride,
                                uint64_t cookie);
/* ZT_ERR_TIMEOUT when no frame is done within timeout_ms (0: poll, <0: the
 * config's timeout); *out stays valid until zt_output_release. */
zt_status zt_accel_dequeue(zt_accel* accel, int timeout_ms, zt_output** out);
int zt_accel_poll_fd(const zt_accel* accel); /* POLLIN: dequeue may succeed */
zt_status zt_accel_stats_get(const zt_accel* accel, zt_accel_stats* stats);

zt_status zt_output_planes(const zt_output* out, zt_planes* planes);
int zt_output_fd(const zt_output* out, unsigned plane); /* dmabuf fd or -1 */
uint64_t zt_output_cookie(const zt_output* out);
void zt_output_release(zt_output* out);

/* The last error of this thread: message and errno (0 if none). */
const char* zt_last_error(void);
int zt_last_errno(void);
const char* zt_status_str(zt_status status);

#ifdef __cplusplus
}
#endif

#endif /* ZYNQTAG_ZYNQTAG_H */
