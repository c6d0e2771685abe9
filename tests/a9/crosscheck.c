/* SPDX-License-Identifier: GPL-2.0-or-later */
/* A small armhf workload for tests/a9/plugins_agree.sh: streaming integer and
 * NEON loops, a random pointer chase beyond the L2, and VFP divisions, so the
 * instruction classes and both cache levels all see traffic. */
#include <arm_neon.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#define N (1u << 19) /* 2 MB of uint32 */

int main(void)
{
    uint32_t *a = malloc(N * sizeof(uint32_t));
    uint32_t *next = malloc(N * sizeof(uint32_t));
    if (!a || !next)
        return 1;
    uint32_t x = 12345;
    for (uint32_t i = 0; i < N; i++) {
        x = x * 1103515245u + 12345u;
        a[i] = x >> 8;
        next[i] = i;
    }
    /* a random cycle over every element (Sattolo) */
    for (uint32_t i = N - 1; i > 0; i--) {
        x = x * 1103515245u + 12345u;
        uint32_t j = x % i, t = next[i];
        next[i] = next[j];
        next[j] = t;
    }
    uint32x4_t acc = vdupq_n_u32(0);
    for (uint32_t i = 0; i < N; i += 4)
        acc = vaddq_u32(acc, vshrq_n_u32(vld1q_u32(a + i), 1));
    uint32_t s = vgetq_lane_u32(acc, 0) + vgetq_lane_u32(acc, 3);
    uint32_t p = 0;
    for (uint32_t k = 0; k < N / 8; k++)
        p = next[p];
    double d = 1.0;
    for (int k = 1; k < 2000; k++)
        d += 1.0 / (double)(k * (int)(a[k] & 7) + 1);
    printf("%u %u %.6f\n", s, p, d);
    free(a);
    free(next);
    return 0;
}
