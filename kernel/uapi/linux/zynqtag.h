/* SPDX-License-Identifier: ((GPL-2.0 WITH Linux-syscall-note) OR MIT) */
/*
 * zynqtag: userspace API of the zynqtag V4L2 mem2mem driver.
 *
 * Shared by the driver (kernel/) and libzynqtag (lib/). Installed as
 * <linux/zynqtag.h>. The plane contents are specified in
 * docs/pixel-pipeline.md and computed by include/zynqtag/pixel.h.
 */
#ifndef _UAPI_LINUX_ZYNQTAG_H
#define _UAPI_LINUX_ZYNQTAG_H

#include <linux/videodev2.h>

/* Driver name reported by VIDIOC_QUERYCAP and used for sysfs discovery. */
#define ZYNQTAG_DRIVER_NAME "zynqtag"

/*
 * OUTPUT queue: V4L2_PIX_FMT_GREY, one plane, 8-bit luma.
 *
 * CAPTURE queue, one of:
 *  - V4L2_PIX_FMT_ZT_MAGTHETA: two planes, each 16 bits per pixel, little
 *    endian, bytesperline >= 2 * width:
 *      plane 0: gradient magnitude, Q9.4, 0..5770
 *      plane 1: gradient direction, binary angle, 65536 == 2 pi,
 *               atan2(gy, gx) with y pointing down the image
 *  - V4L2_PIX_FMT_GREY: one plane, the blurred image, 8 bits per pixel.
 *
 * Hardware limits: width and height ZT_MIN..ZT_MAX (16..2048), every
 * bytesperline a multiple of 8.
 */
#define V4L2_PIX_FMT_ZT_MAGTHETA	v4l2_fourcc('Z', 'T', 'M', 'T')
#define ZYNQTAG_MAGTHETA_PLANE_MAG	0
#define ZYNQTAG_MAGTHETA_PLANE_THETA	1
#define ZYNQTAG_MAGTHETA_NUM_PLANES	2

/*
 * Controls. The class is V4L2_CTRL_CLASS_USER; the ids sit in a private
 * range of 16 at V4L2_CID_USER_BASE + 0xe000 (0x0098e900..0x0098e90f).
 * Mainline reserves driver ranges in v4l2-controls.h upwards from
 * USER_BASE + 0x1000 (MIPI CCS alone has 0x10f0..0x116f, where this range
 * used to sit; 6.12 has reached 0x11c0); vendor trees take offsets of
 * their own (linux-xlnx: 0xc000, vivid: 0xf000); the class ends at
 * 0xf6ff. zynqtag is out of tree and has no reservation: find the
 * control by name or VIDIOC_QUERY_EXT_CTRL rather than by number.
 */
#define V4L2_CID_ZYNQTAG_BASE		(V4L2_CID_USER_BASE + 0xe000)
/* Gaussian blur sigma in hundredths of a pixel, 0..200, default 80. */
#define V4L2_CID_ZYNQTAG_BLUR_SIGMA	(V4L2_CID_ZYNQTAG_BASE + 0)

#endif /* _UAPI_LINUX_ZYNQTAG_H */
