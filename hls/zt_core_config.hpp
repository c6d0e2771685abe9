// Compile-time maxima and tuning of the zynqtag HLS core. The run-time sizes come
// from the control registers (include/zynqtag/regs.h); these only size the line
// buffers, the FIFOs and the AXI adapters, and bound the loop trip counts that
// the synthesis report uses for its latency figures.
#pragma once

#include <zynqtag/pixel.h>
#include <zynqtag/regs.h>

// Frame limits (those of pixel.h): the line buffers hold ZT_HLS_MAX_WIDTH pixels.
#define ZT_HLS_MIN_WIDTH 16
#define ZT_HLS_MAX_WIDTH 2048
#define ZT_HLS_MIN_HEIGHT 16
#define ZT_HLS_MAX_HEIGHT 2048

// The typical frame, for LOOP_TRIPCOUNT's average (the thesis's 640x480).
#define ZT_HLS_TYP_WIDTH 640
#define ZT_HLS_TYP_HEIGHT 480

// AXI4 data path: 64-bit beats, 8 gray pixels or 4 16-bit values per beat.
#define ZT_HLS_BEAT_BYTES 8
// (Values that appear in pragmas are plain literals; static_asserts in
// zt_core.cpp tie them to the limits above.)
#define ZT_HLS_MAX_BEATS_U8 256
#define ZT_HLS_MAX_BEATS_U16 512
#define ZT_HLS_TYP_BEATS_U8 80
#define ZT_HLS_TYP_BEATS_U16 160

// Burst shape of every m_axi adapter: 16 beats is the longest burst the Zynq-7000
// HP ports (AXI3) take without splitting; 8 outstanding reads is what an HP port
// accepts, and 8 outstanding writes keeps each writer streaming without holding
// more than one BRAM18 of write data per adapter.
#define ZT_HLS_BURST_BEATS 16
#define ZT_HLS_OUTSTANDING 8

// FIFO depths between the DATAFLOW processes (elements). The pipeline is one
// chain that forks into three writers and never joins again, so any depth >= 2
// is deadlock-free; these depths absorb a burst of input (2 bursts of 16 beats)
// and let each writer collect a whole burst while the pixel stages keep
// running. Pixel-rate FIFOs are 16 deep: above the longest stall between two
// stages (a reader's DDR latency is absorbed by the beat FIFO instead).
#define ZT_HLS_BEAT_FIFO_DEPTH 32
#define ZT_HLS_PIXEL_FIFO_DEPTH 16

// C/RTL co-simulation: the m_axi depth pragmas (in 64-bit beats) must cover
// what each port reaches from the pointer it is given (bus address 0 of its
// memory; the plane lies a few guard beats in): every buffer of the
// co-simulation testbench (zt_core_tb --quick) is exactly this long.
#define ZT_HLS_COSIM_DEPTH_BEATS 65536
