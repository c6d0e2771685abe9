// zynqtag HLS core: the pixel front of AprilTag (Gaussian blur, gradient
// magnitude, gradient theta) fused into one streaming pass, DDR to DDR.
//
// The control registers are those of include/zynqtag/regs.h: the arguments below
// appear in the same order, each pinned to its offset by an s_axilite pragma in
// zt_core.cpp (tests/hls/regmap_check.cpp proves the two agree). Addresses are
// 32-bit bus addresses, multiples of 8 (one 64-bit beat); strides are in bytes.
// The four pointers are bus address 0 of the core's four AXI4 masters (in C
// simulation: the start of the memory each master sees); the planes lie at
// src + src_addr / 8 and so on.
#pragma once

#include <cstdint>

// The Xilinx headers when they are there (always in synthesis, and in Vitis's
// own C simulation); the project's stand-ins for plain g++ otherwise.
#if defined(__SYNTHESIS__) || __has_include(<hls_stream.h>)
#include <ap_int.h>
#include <hls_stream.h>
#define ZT_HLS_STANDINS 0
#else
#include "sim/zt_ap_uint.hpp"
#include "sim/zt_hls_stream.hpp"
#define ZT_HLS_STANDINS 1
#endif

#include "zt_core_config.hpp"

// One 64-bit AXI beat: 8 gray pixels or 4 16-bit values, the first one in bits
// 7:0 (15:0), i.e. at the lowest address, as AXI is little-endian.
typedef ap_uint<64> zt_beat_t;

// A frame is processed only if its arguments are valid (see zt_core_args_valid);
// otherwise the core touches no memory and signals ap_done at once.
// Every run, valid or refused, first writes ZT_IDENT_VALUE to *ident and
// ZT_VERSION_VALUE to *version (the read-only IDENT and VERSION registers).
void zt_core(uint32_t width, uint32_t height, uint32_t src_stride, uint32_t blur_stride,
             uint32_t mag_stride, uint32_t theta_stride, uint32_t coef01, uint32_t coef23,
             uint32_t planes, uint32_t src_addr, uint32_t blur_addr, uint32_t mag_addr,
             uint32_t theta_addr, const zt_beat_t* src, zt_beat_t* blur, zt_beat_t* mag,
             zt_beat_t* theta, uint32_t* ident, uint32_t* version);

// Bytes that one line of `width` values of `bytes_per_value` occupies in memory:
// the core writes whole beats, so a line is rounded up to 8 bytes.
inline uint32_t zt_core_line_bytes(uint32_t width, uint32_t bytes_per_value) {
#pragma HLS INLINE
    return (width * bytes_per_value + ZT_HLS_BEAT_BYTES - 1) / ZT_HLS_BEAT_BYTES *
           ZT_HLS_BEAT_BYTES;
}

// The Q0.10 coefficients from the COEF01/COEF23 registers.
inline zt_blur_coefs zt_core_unpack_coefs(uint32_t coef01, uint32_t coef23) {
#pragma HLS INLINE
    zt_blur_coefs k;
    k.c[0] = static_cast<uint16_t>(coef01 & ZT_REG_COEF_LO_MASK);
    k.c[1] = static_cast<uint16_t>(coef01 >> ZT_REG_COEF_HI_SHIFT);
    k.c[2] = static_cast<uint16_t>(coef23 & ZT_REG_COEF_LO_MASK);
    k.c[3] = static_cast<uint16_t>(coef23 >> ZT_REG_COEF_HI_SHIFT);
    return k;
}

// The core's acceptance rule, checked once per frame before anything moves:
//  - width and height within ZT_MIN..ZT_MAX (the line buffers' size);
//  - the source address and stride, and the address and stride of each
//    enabled plane, multiples of 8 bytes (whole beats); each of those strides
//    holds a line rounded up to beats (a disabled plane's address and stride
//    are ignored);
//  - a coefficient set the datapath is defined for (zt_blur_coefs_valid: unit
//    gain, c0 + 2 (c1 + c2 + c3) == 1024, and a centre tap of at least
//    ZT_COEF_CENTRE_MIN), which keeps the 14-bit pass values and 12-bit blurred
//    values in range and every side tap's c_i << 6 within 16 bits
//    (zt_blur_coefs_from_sigma always gives such a set).
// Plane-enable bits above ZT_REG_PLANES_ALL are ignored.
inline bool zt_core_args_valid(uint32_t width, uint32_t height, uint32_t src_stride,
                               uint32_t blur_stride, uint32_t mag_stride, uint32_t theta_stride,
                               uint32_t coef01, uint32_t coef23, uint32_t planes, uint32_t src_addr,
                               uint32_t blur_addr, uint32_t mag_addr, uint32_t theta_addr) {
#pragma HLS INLINE
    const zt_blur_coefs k = zt_core_unpack_coefs(coef01, coef23);
    const uint32_t align = ZT_HLS_BEAT_BYTES - 1;
    bool ok = width >= ZT_HLS_MIN_WIDTH && width <= ZT_HLS_MAX_WIDTH &&
              height >= ZT_HLS_MIN_HEIGHT && height <= ZT_HLS_MAX_HEIGHT;
    ok = ok && ((src_addr | src_stride) & align) == 0 && src_stride >= zt_core_line_bytes(width, 1);
    if (planes & ZT_REG_PLANES_BLUR)
        ok = ok && ((blur_addr | blur_stride) & align) == 0 &&
             blur_stride >= zt_core_line_bytes(width, 1);
    if (planes & ZT_REG_PLANES_MAG)
        ok = ok && ((mag_addr | mag_stride) & align) == 0 &&
             mag_stride >= zt_core_line_bytes(width, 2);
    if (planes & ZT_REG_PLANES_THETA)
        ok = ok && ((theta_addr | theta_stride) & align) == 0 &&
             theta_stride >= zt_core_line_bytes(width, 2);
    return ok && zt_blur_coefs_valid(&k);
}
