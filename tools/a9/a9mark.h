/* SPDX-License-Identifier: GPL-2.0-or-later */
/*
 * The marker calls between a program profiled under qemu-arm and the a9prof
 * TCG plugin (tools/a9/a9prof.c). A marker is a system call with a number no
 * kernel defines: the plugin sees it (and its arguments) before QEMU answers
 * -ENOSYS, and a real ARM kernel answers -ENOSYS too, so a marked program
 * runs unchanged on the board.
 *
 *   syscall(ZT_A9_MARK_NR, ZT_A9_MAGIC, op, a, b)
 */
#ifndef ZT_A9_MARK_H
#define ZT_A9_MARK_H

#define ZT_A9_MARK_NR 0x5a39 /* beyond every architecture's table */
#define ZT_A9_MAGIC 0x7a746139 /* "zta9" */

enum zt_a9_op {
    ZT_A9_BEGIN = 1,      /* a: region id: counting into it starts */
    ZT_A9_END = 2,        /* a: region id: counting into it stops */
    ZT_A9_DMA_REGION = 3, /* a: address, b: bytes: memory a device writes (planes) */
    ZT_A9_DMA_WRITE = 4,  /* a: address, b: bytes (0: every region): the device wrote it,
                           * its lines leave the caches */
    ZT_A9_RESET = 5,      /* forget every DMA region */
};

#endif
