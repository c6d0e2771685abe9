# Vitis HLS flow of the zynqtag core (Vitis HLS 2022.2 or later).
#
#   cd hls && vitis_hls -f run_hls.tcl          (or: make -C hls ip; from 2024.2 also
#                                                vitis-run --mode hls --tcl run_hls.tcl)
#
# Steps, switched by environment variables (1 = run, 0 = skip):
#   CSIM    C simulation: the testbench tests/hls/zt_core_tb.cpp against the
#           CPU reference (lib/src/planes)                          default 1
#   CSYNTH  C synthesis                                              default 1
#   COSIM   C/RTL co-simulation (testbench with --quick: small frames) default 0
#   EXPORT  export the IP for Vivado's catalog                       default 1
# Target:
#   ZT_BOARD      snickerdoodle (xc7z010clg400-1, default) | black (xc7z020clg400-3)
#   ZT_CLOCK_MHZ  FCLK_CLK0 as the PS7 is asked for it: 100 (default) or 150.
#                 The PS7 derives FCLK0 from the 1000 MHz IO PLL by integer
#                 dividers: 100 MHz is exact (1000 / 10); for 150 it gives
#                 1000 / 7 = 142.86 MHz, the rate the core then really runs at,
#                 so the core is synthesized for that (a 7 ns period).
# The testbench links libapriltag (Debian: libapriltag-dev); ZT_APRILTAG_INC and
# ZT_APRILTAG_LIB override its include and library directories.
#
#   ZT_OUT        output folder (default hls/build)
# Output: $ZT_OUT/zt_core_<board>/solution_<mhz>mhz/: reports under syn/report
# (csynth.rpt: latency and utilization), the IP under impl/ip (what
# vivado/build_bitstream.tcl takes as ZT_IP_DIR).

proc env_or {name default} {
    if {[info exists ::env($name)] && $::env($name) ne ""} { return $::env($name) }
    return $default
}

set here [file dirname [file normalize [info script]]]
set root [file dirname $here]

set CSIM   [env_or CSIM 1]
set CSYNTH [env_or CSYNTH 1]
set COSIM  [env_or COSIM 0]
set EXPORT [env_or EXPORT 1]
set board  [env_or ZT_BOARD snickerdoodle]
set mhz    [env_or ZT_CLOCK_MHZ 100]
set out    [file normalize [env_or ZT_OUT [file join $here build]]]

switch -- $board {
    snickerdoodle { set part xc7z010clg400-1 }
    black         { set part xc7z020clg400-3 }
    default       { error "ZT_BOARD=$board: use snickerdoodle (xc7z010clg400-1) or black (xc7z020clg400-3)" }
}
switch -- $mhz {
    100     { set period 10.0 }
    150     { set period 7.0 }
    default { error "ZT_CLOCK_MHZ=$mhz: the block design and the docs budget 100 or 150 (142.86) MHz" }
}

set inc "-I$root/include -I$root/kernel/uapi -I$here"
set tb_inc "$inc -I$root/lib/include -I[env_or ZT_APRILTAG_INC /usr/include/apriltag]"
set tb_ld "-L[env_or ZT_APRILTAG_LIB /usr/lib/x86_64-linux-gnu] -lapriltag -lpthread -lm"

file mkdir $out
cd $out
open_project -reset zt_core_$board
set_top zt_core
add_files $here/zt_core.cpp -cflags "-std=c++14 $inc"
# The testbench is C++14 like the core; it reaches the C++17 CPU reference only
# through tests/hls/tb_bridge.hpp (the bridge and the library sources are C++17).
add_files -tb $root/tests/hls/zt_core_tb.cpp -cflags "-std=c++14 $tb_inc"
add_files -tb $root/tests/hls/tb_bridge.cpp -cflags "-std=c++17 $tb_inc"
foreach f {planes_reference.cpp planes_args.cpp error.cpp} {
    add_files -tb $root/lib/src/planes/$f -cflags "-std=c++17 $tb_inc"
}

open_solution -reset solution_${mhz}mhz -flow_target vivado
set_part $part
create_clock -period $period -name default
set_clock_uncertainty 12.5%

# 32-bit AXI addresses (the Zynq-7000's): the m_axi ports drive 32-bit
# addresses, the plane addresses are the 32-bit SRC_ADDR..THETA_ADDR arguments
# of include/zynqtag/regs.h (tests/hls/regmap_check fails if this line goes).
config_interface -m_axi_addr64=false
# Streams between the DATAFLOW processes are FIFOs of the depths set in the source.
config_dataflow -default_channel fifo

# Inlining, stated rather than left to the tool's heuristics:
#  - every function of include/zynqtag/pixel.h that the core calls is inlined
#    into its caller's pipeline. pixel.h is shared C (the kernel model and the
#    CPU backend include it), so it carries no HLS pragmas; the directives are
#    here. Inlined, zt_blur_tap7's array argument is the caller's partitioned
#    window, never a memory port of a sub-module, and each per-pixel function
#    is part of the caller's II=1 pipeline. tests/hls/tcl_flow_check.tcl
#    requires this list to be exactly the pixel.h functions the compiled core
#    calls (found by nm in an -O0 build of hls/zt_core.cpp).
#  - the DATAFLOW processes carry `#pragma HLS INLINE off` in hls/zt_core.cpp
#    (checked by the same test), so each stays a process of its own.
foreach f {zt_blur_coefs_valid zt_blur_finish zt_blur_pixel zt_blur_tap7 zt_blur_to_u8
           zt_gradient zt_mulhi_s16 zt_mulhi_u16 zt_normalize_step zt_polar zt_polar_finish
           zt_polar_fold zt_polar_ratio zt_recip_step} {
    set_directive_inline $f
}
config_export -format ip_catalog -rtl verilog -vendor zynqtag -library hls \
    -version 1.0 -display_name "zynqtag pixel front (blur, magnitude, theta)"

if {$CSIM} {
    csim_design -ldflags $tb_ld
}
if {$CSYNTH} {
    csynth_design
}
if {$COSIM} {
    cosim_design -argv "--quick" -ldflags $tb_ld -trace_level none
}
if {$EXPORT} {
    export_design -format ip_catalog
}
exit
