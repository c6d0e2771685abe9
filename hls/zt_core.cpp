// zynqtag HLS core: one DATAFLOW pass from an 8-bit gray frame in DDR to the
// blurred, magnitude and theta planes in DDR, one pixel per clock.
//
//   read_frame -> unpack_pixels -> blur_vertical -> blur_horizontal
//     -> gradient_window -+-> pack_blur ----------------------> write_plane (blur)
//                         +-> polar_stage -+-> pack_u16 -> write_plane (mag)
//                                          +-> pack_u16 -> write_plane (theta)
//
// The per-pixel arithmetic is include/zynqtag/pixel.h's, called as is; this file
// only moves pixels: line buffers, windows, borders, beats and bursts. Formats
// (pixel.h): pixel Q8.0, pass value Q8.6 (14 bits), blurred B Q8.4 (12 bits),
// gradients Q9.4 signed (13 bits), magnitude Q9.4, theta binary angle.
//
// Borders are replicated (the spec's rule for the blur and for the gradient on
// the blurred image). Each windowed stage runs its loop over the frame plus its
// own lag, so it emits exactly width x height values:
//   blur_vertical    (height + 3) x width    outputs lag inputs by 3 lines
//   blur_horizontal  height x (width + 3)    outputs lag inputs by 3 columns
//   gradient_window  (height + 1) x (width + 1)   1 line and 1 column
// The missing lines/columns past the bottom/right edge are the last real ones
// (replicate); those before the top/left edge come from filling the line buffer
// or window with the first real value.
#include "zt_core.hpp"

static_assert(ZT_HLS_MAX_WIDTH == ZT_MAX_WIDTH && ZT_HLS_MIN_WIDTH == ZT_MIN_WIDTH,
              "config limits follow pixel.h");
static_assert(ZT_HLS_MAX_HEIGHT == ZT_MAX_HEIGHT && ZT_HLS_MIN_HEIGHT == ZT_MIN_HEIGHT,
              "config limits follow pixel.h");
static_assert(ZT_HLS_BEAT_BYTES == ZT_HW_BEAT_BYTES, "64-bit beats, as regs.h says");
static_assert(ZT_HLS_MAX_BEATS_U8 == (ZT_HLS_MAX_WIDTH + 7) / 8, "beats of a gray line");
static_assert(ZT_HLS_MAX_BEATS_U16 == (2 * ZT_HLS_MAX_WIDTH + 7) / 8, "beats of a 16-bit line");
static_assert(ZT_BLUR_TAPS == 7 && ZT_BLUR_RADIUS == 3, "the windows are built for 7 taps");
// Widths of the internal values, for valid coefficients (unit gain in Q0.10).
static_assert((255u << ZT_PASS_FRAC_BITS) < (1u << 14), "a pass value fits 14 bits");
static_assert(ZT_BLUR_MAX < (1u << 12), "blurred value fits 12 bits");

#ifndef __SYNTHESIS__
#include <cstring>
#include <stdexcept>
#include <string>
// Host only: in hardware a line buffer holds whatever the last frame left in
// its BRAM. C simulation fills it with a pattern instead of leaving it
// indeterminate, so a read before the first write of a frame would change the
// output, and the testbench would see it.
#define ZT_SIM_SCRAMBLE(array) std::memset(array, 0xa5, sizeof(array))
#else
#define ZT_SIM_SCRAMBLE(array)
#endif

// ZT_PROCESS marks each process of the DATAFLOW region. In synthesis (and in
// Vitis's own csim) it is the plain call. With the project's stand-ins it can
// also run each process in its own thread over FIFOs of the STREAM pragmas'
// depths (hls/sim/zt_hls_stream.hpp, zt_core_tb --threaded), which proves those
// depths deadlock-free.
#if ZT_HLS_STANDINS && !defined(__SYNTHESIS__)
#define ZT_PROCESS(call) zt_sim::process([&] { call; })
#define ZT_DATAFLOW_JOIN() zt_sim::join()
#else
#define ZT_PROCESS(call) call
#define ZT_DATAFLOW_JOIN()
#endif

namespace {

typedef ap_uint<14> zt_pass_t;  // a line after the vertical pass, Q8.6 (0..16320)
typedef ap_uint<12> zt_blur_t;  // blurred value B, Q8.4

// Central differences at one pixel, Q9.4 signed (13 bits used).
struct zt_grad_t {
    int16_t gx;
    int16_t gy;
};

const unsigned kLag = ZT_BLUR_RADIUS;  // lines/columns of the 7-tap window's lag

// ---------------------------------------------------------------------------
// Memory side: bursts of 64-bit beats.
// ---------------------------------------------------------------------------

// Beat index of a plane's first beat: `mem` is bus address 0 (m_axi offset=off),
// `addr` the plane's bus address, 8-byte aligned (zt_core_args_valid). Line
// indices are 64-bit: base + b can never wrap inside a frame (at most
// 2^29 + 2047 x 2^29 + 511), so the accesses of a line are provably consecutive
// and HLS infers one burst per line.
inline uint64_t zt_plane_base(uint32_t addr) {
#pragma HLS INLINE
    return uint64_t{addr} / ZT_HLS_BEAT_BYTES;
}

// One burst per line: ceil(width / 8) beats from addr + y * stride.
void read_frame(const zt_beat_t* mem, uint32_t addr, uint16_t width, uint16_t height,
                uint32_t stride, hls::stream<zt_beat_t>& out) {
#pragma HLS INLINE off
    const uint16_t beats = static_cast<uint16_t>((width + 7u) / 8u);
    const uint64_t stride_beats = stride / ZT_HLS_BEAT_BYTES;
    uint64_t base = zt_plane_base(addr);
READ_LINES:
    for (uint16_t y = 0; y < height; ++y) {
#pragma HLS LOOP_TRIPCOUNT min = 16 max = 2048 avg = 480
    READ_BEATS:
        for (uint16_t b = 0; b < beats; ++b) {
#pragma HLS PIPELINE II = 1
#pragma HLS LOOP_TRIPCOUNT min = 2 max = 256 avg = 80
            out.write(mem[base + b]);
        }
        base += stride_beats;
    }
}

// One burst per line of `beats` beats to addr + y * stride. A disabled plane's
// stream is drained without a single memory access.
void write_plane(hls::stream<zt_beat_t>& in, zt_beat_t* mem, uint32_t addr, uint16_t height,
                 uint16_t beats, uint32_t stride, bool enable) {
#pragma HLS INLINE off
    const uint64_t stride_beats = stride / ZT_HLS_BEAT_BYTES;
    uint64_t base = zt_plane_base(addr);
    if (enable) {
    WRITE_LINES:
        for (uint16_t y = 0; y < height; ++y) {
#pragma HLS LOOP_TRIPCOUNT min = 16 max = 2048 avg = 480
        WRITE_BEATS:
            for (uint16_t b = 0; b < beats; ++b) {
#pragma HLS PIPELINE II = 1
#pragma HLS LOOP_TRIPCOUNT min = 2 max = 512 avg = 160
                mem[base + b] = in.read();
            }
            base += stride_beats;
        }
    } else {
    DRAIN_LINES:
        for (uint16_t y = 0; y < height; ++y) {
#pragma HLS LOOP_TRIPCOUNT min = 16 max = 2048 avg = 480
        DRAIN_BEATS:
            for (uint16_t b = 0; b < beats; ++b) {
#pragma HLS PIPELINE II = 1
#pragma HLS LOOP_TRIPCOUNT min = 2 max = 512 avg = 160
                in.read();
            }
        }
    }
}

// Beats to pixels: 8 per beat, the tail of a line's last beat dropped.
void unpack_pixels(hls::stream<zt_beat_t>& in, uint16_t width, uint32_t pixels,
                   hls::stream<uint8_t>& out) {
#pragma HLS INLINE off
    uint64_t beat = 0;
    uint16_t x = 0;
UNPACK:
    for (uint32_t i = 0; i < pixels; ++i) {
#pragma HLS PIPELINE II = 1
#pragma HLS LOOP_TRIPCOUNT min = 256 max = 4194304 avg = 307200
        const unsigned lane = x & 7u;
        if (lane == 0)
            beat = in.read().to_uint64();
        out.write(static_cast<uint8_t>(beat >> (8 * lane)));
        x = x + 1u == width ? uint16_t{0} : static_cast<uint16_t>(x + 1u);
    }
}

// Values to beats, kLanes per beat; a line's last beat is closed early and its
// unused lanes are zero (so the core never writes past the line rounded up to
// a beat).
template <unsigned kLanes, unsigned kBits, class T>
void pack_lanes(T value, uint16_t x, uint16_t width, T (&lanes)[kLanes],
                hls::stream<zt_beat_t>& out) {
#pragma HLS INLINE
    const unsigned lane = x % kLanes;
    lanes[lane] = value;
    if (lane == kLanes - 1 || x + 1u == width) {
        uint64_t beat = 0;
    PACK_LANES:
        for (unsigned i = 0; i < kLanes; ++i) {
#pragma HLS UNROLL
            const uint64_t v = i <= lane ? uint64_t{lanes[i]} : 0;
            beat |= v << (kBits * i);
        }
        out.write(zt_beat_t(beat));
    }
}

// Blurred plane: B (Q8.4) rounded to 8 bits, 8 pixels per beat.
void pack_blur(hls::stream<zt_blur_t>& in, uint16_t width, uint32_t pixels,
               hls::stream<zt_beat_t>& out) {
#pragma HLS INLINE off
    uint8_t lanes[8];
#pragma HLS ARRAY_PARTITION variable = lanes complete
    uint16_t x = 0;
PACK_BLUR:
    for (uint32_t i = 0; i < pixels; ++i) {
#pragma HLS PIPELINE II = 1
#pragma HLS LOOP_TRIPCOUNT min = 256 max = 4194304 avg = 307200
        const uint8_t v = zt_blur_to_u8(in.read().to_uint());
        pack_lanes<8, 8>(v, x, width, lanes, out);
        x = x + 1u == width ? uint16_t{0} : static_cast<uint16_t>(x + 1u);
    }
}

// Magnitude and theta planes: 16-bit values, 4 per beat.
void pack_u16(hls::stream<uint16_t>& in, uint16_t width, uint32_t pixels,
              hls::stream<zt_beat_t>& out) {
#pragma HLS INLINE off
    uint16_t lanes[4];
#pragma HLS ARRAY_PARTITION variable = lanes complete
    uint16_t x = 0;
PACK_U16:
    for (uint32_t i = 0; i < pixels; ++i) {
#pragma HLS PIPELINE II = 1
#pragma HLS LOOP_TRIPCOUNT min = 256 max = 4194304 avg = 307200
        pack_lanes<4, 16>(in.read(), x, width, lanes, out);
        x = x + 1u == width ? uint16_t{0} : static_cast<uint16_t>(x + 1u);
    }
}

// ---------------------------------------------------------------------------
// Pixel side: line buffers, windows and the shared per-pixel arithmetic.
// ---------------------------------------------------------------------------

// Vertical 7-tap pass on 8-bit pixels: Q8.6 values. Six line buffers hold the
// six lines above the incoming one; each is a BRAM read and written once per
// clock at the same column (the lines shift up per column, so no row-index
// multiplexers are needed). Above the top, the lines are filled with line 0;
// below the bottom, the newest line (line height-1) is fed in again.
void blur_vertical(hls::stream<uint8_t>& in, uint16_t width, uint16_t height, uint32_t pixels,
                   uint32_t coef01, uint32_t coef23, hls::stream<zt_pass_t>& out) {
#pragma HLS INLINE off
    uint8_t lines[ZT_BLUR_TAPS - 1][ZT_HLS_MAX_WIDTH];
#pragma HLS ARRAY_PARTITION variable = lines complete dim = 1
#pragma HLS BIND_STORAGE variable = lines type = ram_s2p impl = bram
#pragma HLS DEPENDENCE variable = lines type = inter dependent = false
    ZT_SIM_SCRAMBLE(lines);
    const zt_blur_coefs k = zt_core_unpack_coefs(coef01, coef23);
    const uint32_t total = pixels + kLag * width;  // (height + 3) x width
    uint16_t r = 0, x = 0;                         // r: incoming line, output line r - 3
VBLUR:
    for (uint32_t i = 0; i < total; ++i) {
#pragma HLS PIPELINE II = 1
#pragma HLS LOOP_TRIPCOUNT min = 304 max = 4200448 avg = 309120
        uint8_t stored[ZT_BLUR_TAPS - 1];  // one read per line buffer per clock
#pragma HLS ARRAY_PARTITION variable = stored complete
    VBLUR_READ:
        for (unsigned t = 0; t < ZT_BLUR_TAPS - 1; ++t) {
#pragma HLS UNROLL
            stored[t] = lines[t][x];
        }
        const uint8_t newest = r < height ? in.read() : stored[ZT_BLUR_TAPS - 2];
        uint8_t taps[ZT_BLUR_TAPS];
        int16_t values[ZT_BLUR_TAPS];
#pragma HLS ARRAY_PARTITION variable = taps complete
#pragma HLS ARRAY_PARTITION variable = values complete
    VBLUR_TAPS:
        for (unsigned t = 0; t < ZT_BLUR_TAPS - 1; ++t) {
#pragma HLS UNROLL
            taps[t] = r == 0 ? newest : stored[t];
        }
        taps[ZT_BLUR_TAPS - 1] = newest;
    VBLUR_SHIFT:
        for (unsigned t = 0; t < ZT_BLUR_TAPS - 1; ++t) {
#pragma HLS UNROLL
            lines[t][x] = taps[t + 1];
        }
    VBLUR_VALUES:
        for (unsigned t = 0; t < ZT_BLUR_TAPS; ++t) {
#pragma HLS UNROLL
            values[t] = zt_blur_pixel(taps[t]);
        }
        if (r >= kLag)
            out.write(zt_pass_t(zt_blur_tap7(values, &k)));
        if (x + 1u == width) {
            x = 0;
            ++r;
        } else {
            ++x;
        }
    }
}

// Horizontal 7-tap pass on the Q8.6 values, then rounding to B (Q8.4). A 7-wide
// shift register; at the start of a line it is filled with the first value, past
// the end the last value is shifted in again.
void blur_horizontal(hls::stream<zt_pass_t>& in, uint16_t width, uint16_t height, uint32_t pixels,
                     uint32_t coef01, uint32_t coef23, hls::stream<zt_blur_t>& out) {
#pragma HLS INLINE off
    int16_t window[ZT_BLUR_TAPS] = {};
#pragma HLS ARRAY_PARTITION variable = window complete
    const zt_blur_coefs k = zt_core_unpack_coefs(coef01, coef23);
    const uint32_t line = uint32_t{width} + kLag;
    const uint32_t total = pixels + kLag * height;  // height x (width + 3)
    uint16_t c = 0;                                 // incoming column, output column c - 3
HBLUR:
    for (uint32_t i = 0; i < total; ++i) {
#pragma HLS PIPELINE II = 1
#pragma HLS LOOP_TRIPCOUNT min = 304 max = 4200448 avg = 308640
        const int16_t newest =
            c < width ? static_cast<int16_t>(in.read().to_uint()) : window[ZT_BLUR_TAPS - 1];
    HBLUR_SHIFT:
        for (unsigned t = 0; t < ZT_BLUR_TAPS - 1; ++t) {
#pragma HLS UNROLL
            window[t] = c == 0 ? newest : window[t + 1];
        }
        window[ZT_BLUR_TAPS - 1] = newest;
        if (c >= kLag)
            out.write(zt_blur_t(zt_blur_finish(zt_blur_tap7(window, &k))));
        c = c + 1u == line ? uint16_t{0} : static_cast<uint16_t>(c + 1u);
    }
}

// 3x3 window on B for the central differences. Two line buffers of 12-bit B;
// the window's newest column is (above, centre, below) = lines y-1, y, y+1 of
// the output line y = r - 1. Top: the first line fills all three rows; bottom:
// line height-1 is fed in again; left: the first column fills the window; right:
// the last column is repeated.
void gradient_window(hls::stream<zt_blur_t>& in, uint16_t width, uint16_t height, uint32_t pixels,
                     hls::stream<zt_blur_t>& blurred, hls::stream<zt_grad_t>& grad) {
#pragma HLS INLINE off
    uint16_t lines[2][ZT_HLS_MAX_WIDTH];
#pragma HLS ARRAY_PARTITION variable = lines complete dim = 1
#pragma HLS BIND_STORAGE variable = lines type = ram_s2p impl = bram
#pragma HLS DEPENDENCE variable = lines type = inter dependent = false
    uint16_t win[3][3] = {};  // [row above/centre/below][column left/centre/right]
#pragma HLS ARRAY_PARTITION variable = win complete dim = 0
    ZT_SIM_SCRAMBLE(lines);
    const uint32_t line = uint32_t{width} + 1;
    const uint32_t total = pixels + width + height + 1;  // (height + 1) x (width + 1)
    uint16_t r = 0, c = 0;
GRAD:
    for (uint32_t i = 0; i < total; ++i) {
#pragma HLS PIPELINE II = 1
#pragma HLS LOOP_TRIPCOUNT min = 289 max = 4198401 avg = 308321
        uint16_t col[3];
#pragma HLS ARRAY_PARTITION variable = col complete
        if (c < width) {
            const uint16_t above = lines[0][c], centre = lines[1][c];  // one read each
            const uint16_t below = r < height ? static_cast<uint16_t>(in.read()) : centre;
            col[0] = r == 0 ? below : above;
            col[1] = r == 0 ? below : centre;
            col[2] = below;
            lines[0][c] = col[1];
            lines[1][c] = col[2];
        } else {
            col[0] = win[0][2];
            col[1] = win[1][2];
            col[2] = win[2][2];
        }
    GRAD_SHIFT:
        for (unsigned k = 0; k < 3; ++k) {
#pragma HLS UNROLL
            win[k][0] = c == 0 ? col[k] : win[k][1];
            win[k][1] = c == 0 ? col[k] : win[k][2];
            win[k][2] = col[k];
        }
        if (r >= 1 && c >= 1) {
            zt_grad_t g;
            g.gx = zt_gradient(win[1][2], win[1][0]);
            g.gy = zt_gradient(win[2][1], win[0][1]);
            blurred.write(zt_blur_t(win[1][1]));
            grad.write(g);
        }
        if (c + 1u == line) {
            c = 0;
            ++r;
        } else {
            ++c;
        }
    }
}

// Magnitude and theta from one datapath (zt_polar: octant fold, a leading-zero
// normalisation, a Newton reciprocal and two short polynomials: 15 multiplies
// of 16 x 16 bits, each one DSP48 slice, 16-bit adds), pipelined at one pixel
// per clock; no division, no tables.
void polar_stage(hls::stream<zt_grad_t>& in, uint32_t pixels, hls::stream<uint16_t>& mag_out,
                 hls::stream<uint16_t>& theta_out) {
#pragma HLS INLINE off
POLAR:
    for (uint32_t i = 0; i < pixels; ++i) {
#pragma HLS PIPELINE II = 1
#pragma HLS LOOP_TRIPCOUNT min = 256 max = 4194304 avg = 307200
        const zt_grad_t g = in.read();
        uint16_t mag = 0, theta = 0;
        zt_polar(g.gx, g.gy, &mag, &theta);
        mag_out.write(mag);
        theta_out.write(theta);
    }
}

#ifndef __SYNTHESIS__
// Host check: after a frame every FIFO is empty, else a producer and its
// consumer disagree on the element count (a hang or a stale value in hardware).
// (Non-const: Xilinx's hls::stream declares empty() and size() non-const.)
template <class T>
void expect_drained(hls::stream<T>& s, const char* name) {
    if (!s.empty())
        throw std::logic_error(std::string("zt_core: stream ") + name + " holds " +
                               std::to_string(s.size()) + " elements after the frame");
}
#endif

void zt_core_dataflow(uint16_t width, uint16_t height, uint32_t pixels, uint32_t src_stride,
                      uint32_t blur_stride, uint32_t mag_stride, uint32_t theta_stride,
                      uint32_t coef01, uint32_t coef23, bool blur_on, bool mag_on, bool theta_on,
                      uint16_t beats_u8, uint16_t beats_u16, uint32_t src_addr, uint32_t blur_addr,
                      uint32_t mag_addr, uint32_t theta_addr, const zt_beat_t* src, zt_beat_t* blur,
                      zt_beat_t* mag, zt_beat_t* theta) {
#pragma HLS INLINE off
#pragma HLS DATAFLOW
    hls::stream<zt_beat_t> src_beats("src_beats");
    hls::stream<uint8_t> gray("gray");
    hls::stream<zt_pass_t> vsums("vsums");
    hls::stream<zt_blur_t> blurred("blurred");
    hls::stream<zt_blur_t> centre("centre");
    hls::stream<zt_grad_t> grad("grad");
    hls::stream<uint16_t> mag_values("mag_values");
    hls::stream<uint16_t> theta_values("theta_values");
    hls::stream<zt_beat_t> blur_beats("blur_beats");
    hls::stream<zt_beat_t> mag_beats("mag_beats");
    hls::stream<zt_beat_t> theta_beats("theta_beats");
#pragma HLS STREAM variable = src_beats depth = 32
#pragma HLS STREAM variable = gray depth = 16
#pragma HLS STREAM variable = vsums depth = 16
#pragma HLS STREAM variable = blurred depth = 16
#pragma HLS STREAM variable = centre depth = 16
#pragma HLS STREAM variable = grad depth = 16
#pragma HLS STREAM variable = mag_values depth = 16
#pragma HLS STREAM variable = theta_values depth = 16
#pragma HLS STREAM variable = blur_beats depth = 32
#pragma HLS STREAM variable = mag_beats depth = 32
#pragma HLS STREAM variable = theta_beats depth = 32

    ZT_PROCESS(read_frame(src, src_addr, width, height, src_stride, src_beats));
    ZT_PROCESS(unpack_pixels(src_beats, width, pixels, gray));
    ZT_PROCESS(blur_vertical(gray, width, height, pixels, coef01, coef23, vsums));
    ZT_PROCESS(blur_horizontal(vsums, width, height, pixels, coef01, coef23, blurred));
    ZT_PROCESS(gradient_window(blurred, width, height, pixels, centre, grad));
    ZT_PROCESS(pack_blur(centre, width, pixels, blur_beats));
    ZT_PROCESS(polar_stage(grad, pixels, mag_values, theta_values));
    ZT_PROCESS(pack_u16(mag_values, width, pixels, mag_beats));
    ZT_PROCESS(pack_u16(theta_values, width, pixels, theta_beats));
    ZT_PROCESS(write_plane(blur_beats, blur, blur_addr, height, beats_u8, blur_stride, blur_on));
    ZT_PROCESS(write_plane(mag_beats, mag, mag_addr, height, beats_u16, mag_stride, mag_on));
    ZT_PROCESS(
        write_plane(theta_beats, theta, theta_addr, height, beats_u16, theta_stride, theta_on));
    ZT_DATAFLOW_JOIN();

#ifndef __SYNTHESIS__
    expect_drained(src_beats, "src_beats");
    expect_drained(gray, "gray");
    expect_drained(vsums, "vsums");
    expect_drained(blurred, "blurred");
    expect_drained(centre, "centre");
    expect_drained(grad, "grad");
    expect_drained(mag_values, "mag_values");
    expect_drained(theta_values, "theta_values");
    expect_drained(blur_beats, "blur_beats");
    expect_drained(mag_beats, "mag_beats");
    expect_drained(theta_beats, "theta_beats");
#endif
}

}  // namespace

// Top function. Every register argument is pinned to its offset in
// include/zynqtag/regs.h (checked by tests/hls/regmap_check.cpp), one 32-bit
// value per 8-byte slot.
//  - The plane addresses are plain scalar arguments (SRC_ADDR..THETA_ADDR), and
//    the four m_axi ports have no offset register (offset=off: each port's
//    base is bus address 0, 32-bit addresses by config_interface
//    -m_axi_addr64=false). So the core sees every address and refuses one that
//    is not 8-byte aligned, as it refuses any other bad argument.
//  - `ident` and `version` are output scalars on s_axilite (no m_axi): each is
//    a read-only data register with its ap_vld control register 4 bytes above.
// Four m_axi bundles, one per plane: in a DATAFLOW region each adapter belongs
// to one process, and each writer keeps its own bursts in flight; the block
// design (hls/vivado/zt_bd.tcl) takes them onto the PS7's HP ports.
void zt_core(uint32_t width, uint32_t height, uint32_t src_stride, uint32_t blur_stride,
             uint32_t mag_stride, uint32_t theta_stride, uint32_t coef01, uint32_t coef23,
             uint32_t planes, uint32_t src_addr, uint32_t blur_addr, uint32_t mag_addr,
             uint32_t theta_addr, const zt_beat_t* src, zt_beat_t* blur, zt_beat_t* mag,
             zt_beat_t* theta, uint32_t* ident, uint32_t* version) {
#pragma HLS INTERFACE mode = ap_ctrl_hs port = return
#pragma HLS INTERFACE mode = s_axilite port = return bundle = control
#pragma HLS INTERFACE mode = s_axilite port = width bundle = control offset = 0x10
#pragma HLS INTERFACE mode = s_axilite port = height bundle = control offset = 0x18
#pragma HLS INTERFACE mode = s_axilite port = src_stride bundle = control offset = 0x20
#pragma HLS INTERFACE mode = s_axilite port = blur_stride bundle = control offset = 0x28
#pragma HLS INTERFACE mode = s_axilite port = mag_stride bundle = control offset = 0x30
#pragma HLS INTERFACE mode = s_axilite port = theta_stride bundle = control offset = 0x38
#pragma HLS INTERFACE mode = s_axilite port = coef01 bundle = control offset = 0x40
#pragma HLS INTERFACE mode = s_axilite port = coef23 bundle = control offset = 0x48
#pragma HLS INTERFACE mode = s_axilite port = planes bundle = control offset = 0x50
#pragma HLS INTERFACE mode = s_axilite port = src_addr bundle = control offset = 0x58
#pragma HLS INTERFACE mode = s_axilite port = blur_addr bundle = control offset = 0x60
#pragma HLS INTERFACE mode = s_axilite port = mag_addr bundle = control offset = 0x68
#pragma HLS INTERFACE mode = s_axilite port = theta_addr bundle = control offset = 0x70
#pragma HLS INTERFACE mode = s_axilite port = ident bundle = control offset = 0x78
#pragma HLS INTERFACE mode = s_axilite port = version bundle = control offset = 0x80
    // clang-format off
#pragma HLS INTERFACE mode = m_axi port = src bundle = gmem_src offset = off depth = 65536 \
    max_read_burst_length = 16 num_read_outstanding = 8 \
    max_write_burst_length = 2 num_write_outstanding = 1
#pragma HLS INTERFACE mode = m_axi port = blur bundle = gmem_blur offset = off depth = 65536 \
    max_write_burst_length = 16 num_write_outstanding = 8 \
    max_read_burst_length = 2 num_read_outstanding = 1
#pragma HLS INTERFACE mode = m_axi port = mag bundle = gmem_mag offset = off depth = 65536 \
    max_write_burst_length = 16 num_write_outstanding = 8 \
    max_read_burst_length = 2 num_read_outstanding = 1
#pragma HLS INTERFACE mode = m_axi port = theta bundle = gmem_theta offset = off depth = 65536 \
    max_write_burst_length = 16 num_write_outstanding = 8 \
    max_read_burst_length = 2 num_read_outstanding = 1
    // clang-format on

    // Identification, written by every run before anything else (regs.h: the
    // registers read 0 after a reset until the first run).
    *ident = ZT_IDENT_VALUE;
    *version = ZT_VERSION_VALUE;
    if (!zt_core_args_valid(width, height, src_stride, blur_stride, mag_stride, theta_stride,
                            coef01, coef23, planes, src_addr, blur_addr, mag_addr, theta_addr))
        return;
    // The one multiplication of the run-time sizes; every loop bound derives from
    // it by additions. Width and height are at most 2048 here, so it is a 12 x 12
    // bit product (one DSP48E1, 25 x 18), not a 32 x 32 one (three).
    const ap_uint<12> w12 = width, h12 = height;
    const uint32_t pixels = w12.to_uint() * h12.to_uint();
    zt_core_dataflow(static_cast<uint16_t>(width), static_cast<uint16_t>(height), pixels,
                     src_stride, blur_stride, mag_stride, theta_stride, coef01, coef23,
                     (planes & ZT_REG_PLANES_BLUR) != 0, (planes & ZT_REG_PLANES_MAG) != 0,
                     (planes & ZT_REG_PLANES_THETA) != 0,
                     static_cast<uint16_t>(zt_core_line_bytes(width, 1) / 8),
                     static_cast<uint16_t>(zt_core_line_bytes(width, 2) / 8), src_addr, blur_addr,
                     mag_addr, theta_addr, src, blur, mag, theta);
}
