/* SPDX-License-Identifier: GPL-2.0 */
/*
 * zynqtag: every difference between the kernels the driver builds against,
 * in one place. Tested: Debian's 6.1 and 6.12 armmp kernels.
 */
#ifndef ZYNQTAG_COMPAT_H
#define ZYNQTAG_COMPAT_H

#include <linux/dma-mapping.h>
#include <linux/version.h>

/* <asm/unaligned.h> moved to <linux/unaligned.h> in 6.12. */
#if LINUX_VERSION_CODE >= KERNEL_VERSION(6, 12, 0)
#include <linux/unaligned.h>
#else
#include <asm/unaligned.h>
#endif

/*
 * platform_driver.remove returns void from 6.11 on (6.3..6.10 had it as
 * remove_new); 6.1 has only the int-returning remove.
 */
#if LINUX_VERSION_CODE >= KERNEL_VERSION(6, 11, 0)
#define ZT_REMOVE_RETURNS_INT	0
#else
#define ZT_REMOVE_RETURNS_INT	1
#endif

/*
 * Up to 6.12, vb2 drops queue->lock around a blocking DQBUF only through
 * the wait_prepare/wait_finish ops; from 6.13 on it uses queue->lock
 * itself and the ops are deprecated (removed in 6.15).
 */
#if LINUX_VERSION_CODE < KERNEL_VERSION(6, 13, 0)
#define ZT_NEED_VB2_WAIT_OPS	1
#else
#define ZT_NEED_VB2_WAIT_OPS	0
#endif

/* dma_set_max_seg_size() cannot fail from 6.12 on and returns void. */
static inline int zt_dma_set_max_seg_size(struct device *dev,
					  unsigned int size)
{
#if LINUX_VERSION_CODE >= KERNEL_VERSION(6, 12, 0)
	dma_set_max_seg_size(dev, size);
	return 0;
#else
	return dma_set_max_seg_size(dev, size);
#endif
}

#endif /* ZYNQTAG_COMPAT_H */
