# Dry run of the Xilinx Tcl flows without the Xilinx tools: hls/run_hls.tcl,
# hls/vivado/build_bitstream.tcl and hls/vivado/zt_bd.tcl are sourced in a
# plain tclsh whose Vitis HLS / Vivado commands are stand-ins that only record
# their arguments. The checks then prove what the scripts would ask the tools
# for: the right part per board, clock period, steps per variable, files that
# exist, 32-bit m_axi addresses, and a block design with the control port on
# M_AXI_GP0 at 0x43C00000, each m_axi bundle of the HLS source on a 64-bit HP
# port of its own through an AXI4-to-AXI3 converter (no crossbar), each seeing
# the board's whole DDR, the interrupt on IRQ_F2P, FCLK_CLK0 as the only clock,
# and bitstream names that match the device-tree overlays.
# It also reads hls/zt_core.cpp for what the source states for synthesis:
# inlining (set_directive_inline for exactly the pixel.h functions the core
# calls, listed in PIXEL_CALLS by tests/hls/pixel_calls.sh from the compiled
# core; INLINE off in every DATAFLOW process) and the LOOP_TRIPCOUNTs (each
# equal to its loop's trip count at the smallest, largest and typical frame).
# It cannot prove the tools accept every option: that needs Vitis and Vivado.
#
#   tclsh tcl_flow_check.tcl ROOT WORKDIR PIXEL_CALLS
if {$argc != 3} {
    puts stderr "usage: tclsh tcl_flow_check.tcl ROOT WORKDIR PIXEL_CALLS"
    exit 2
}
set root [file normalize [lindex $argv 0]]
set work [file normalize [lindex $argv 1]]
set pixel_calls_file [lindex $argv 2]
file delete -force $work
file mkdir $work

set failures 0
proc check {cond what} {
    if {[uplevel 1 [list expr $cond]]} {
        puts "ok   $what"
    } else {
        puts "FAIL $what"
        incr ::failures
    }
}

# Runs a script in a fresh interpreter with recording stand-ins for the tool
# commands; returns the list of recorded calls {command arg...}, or
# {ERROR message} if the script raised an error.
proc dry_run {script env_vars stubs {preamble ""}} {
    foreach k {CSIM CSYNTH COSIM EXPORT ZT_BOARD ZT_CLOCK_MHZ ZT_OUT ZT_IP_DIR ZT_PS7_PRESET ZT_JOBS ZT_DDR_MB} {
        catch {unset ::env($k)}
    }
    foreach {k v} $env_vars { set ::env($k) $v }
    set i [interp create]
    $i eval {set ::calls {}}
    foreach s $stubs {
        $i eval [list proc $s args "lappend ::calls \[linsert \$args 0 $s\]; return {}"]
    }
    # exit must not end the checker
    $i eval {rename exit _exit; proc exit args { lappend ::calls [list exit] }}
    $i eval $preamble
    if {[catch {$i eval [list source $script]} msg]} {
        set calls [list [list ERROR $msg]]
    } else {
        set calls [$i eval {set ::calls}]
    }
    interp delete $i
    return $calls
}

proc calls_of {calls cmd} {
    set out {}
    foreach c $calls {
        if {[lindex $c 0] eq $cmd} { lappend out $c }
    }
    return $out
}
proc has_call {calls cmd} { expr {[llength [calls_of $calls $cmd]] > 0} }

# ---------------------------------------------------------------------------
# run_hls.tcl
# ---------------------------------------------------------------------------
set hls_stubs {open_project set_top add_files open_solution set_part create_clock
    set_clock_uncertainty config_interface config_dataflow config_export csim_design
    csynth_design cosim_design export_design set_directive_inline}
set run_hls [file join $root hls run_hls.tcl]

set c [dry_run $run_hls [list ZT_OUT $work/hls-default] $hls_stubs]
check {[lindex $c 0 0] ne "ERROR"} "run_hls.tcl (defaults) runs: [lindex $c 0]"
check {[lindex [calls_of $c set_part] 0 1] eq "xc7z010clg400-1"} "default part is xc7z010clg400-1"
check {[lindex [calls_of $c set_top] 0 1] eq "zt_core"} "top function is zt_core"
set period [lindex [calls_of $c create_clock] 0 2]
check {abs($period - 10.0) < 1e-6} "default clock period 10 ns (100 MHz), got $period"
check {[has_call $c csim_design] && [has_call $c csynth_design] && [has_call $c export_design]} \
    "default steps: csim, csynth, export"
check {![has_call $c cosim_design]} "co-simulation off by default"
set ci [join [calls_of $c config_interface]]
check {[string match "*-m_axi_addr64=false*" $ci]} "32-bit m_axi addresses (config_interface)"
set missing {}
foreach a [calls_of $c add_files] {
    set args [lrange $a 1 end]
    if {[lindex $args 0] eq "-tb"} { set args [lrange $args 1 end] }
    set f [lindex $args 0]
    if {![file exists $f]} { lappend missing $f }
}
check {[llength [calls_of $c add_files]] >= 2 && [llength $missing] == 0} \
    "every file run_hls.tcl adds exists ([llength [calls_of $c add_files]] files) $missing"
set tb_added 0
foreach a [calls_of $c add_files] {
    if {[lindex $a 1] eq "-tb" && [string match "*zt_core_tb.cpp" [lindex $a 2]]} { set tb_added 1 }
}
check {$tb_added} "the csim testbench is tests/hls/zt_core_tb.cpp"
set tb_std ""
foreach a [calls_of $c add_files] {
    if {[lindex $a 1] eq "-tb" && [string match "*zt_core_tb.cpp" [lindex $a 2]]} {
        regexp -- {-std=(\S+)} [lindex $a 4] -> tb_std
    }
}
check {$tb_std eq "c++14"} "the testbench is compiled as C++14, as Vitis's csim does (got $tb_std)"

# Inlining: set_directive_inline for exactly the pixel.h functions the core calls.
set fh [open $pixel_calls_file]
set pixel_calls [lsort -unique [split [string trim [read $fh]]]]
close $fh
set inlined {}
set not_plain {}
foreach d [calls_of $c set_directive_inline] {
    if {[llength $d] != 2} { lappend not_plain $d }
    lappend inlined [lindex $d end]
}
set inlined [lsort -unique $inlined]
check {[llength $pixel_calls] >= 10} "the core calls [llength $pixel_calls] pixel.h functions"
check {$inlined eq $pixel_calls} \
    "set_directive_inline for exactly the pixel.h functions the core calls (missing:\
     [lmap f $pixel_calls {expr {$f in $inlined ? [continue] : $f}}], extra:\
     [lmap f $inlined {expr {$f in $pixel_calls ? [continue] : $f}}])"
check {[llength $not_plain] == 0} "every pixel.h function is inlined plainly (not off, not recursive): $not_plain"

set c [dry_run $run_hls [list ZT_OUT $work/hls-black ZT_BOARD black ZT_CLOCK_MHZ 150 CSIM 0 \
    COSIM 1 EXPORT 0] $hls_stubs]
check {[lindex [calls_of $c set_part] 0 1] eq "xc7z020clg400-3"} "ZT_BOARD=black: part xc7z020clg400-3"
set period [lindex [calls_of $c create_clock] 0 2]
check {abs($period - 7.0) < 1e-6} \
    "ZT_CLOCK_MHZ=150: synthesized for the 1000/7 = 142.86 MHz FCLK0 really runs at (7 ns), got $period"
check {![has_call $c csim_design] && ![has_call $c export_design] && [has_call $c cosim_design]} \
    "CSIM=0 EXPORT=0 COSIM=1 switch the steps"
check {[string match "*--quick*" [join [calls_of $c cosim_design]]]} \
    "co-simulation runs the testbench's --quick cases"

set c [dry_run $run_hls [list ZT_OUT $work/hls-bad ZT_BOARD zedboard] $hls_stubs]
check {[lindex $c 0 0] eq "ERROR"} "an unknown board is an error: [lindex $c 0 1]"

# ---------------------------------------------------------------------------
# build_bitstream.tcl + zt_bd.tcl
# ---------------------------------------------------------------------------
set viv_stubs {create_project update_ip_catalog generate_target add_files update_compile_order
    launch_runs wait_on_run open_run report_utilization report_timing_summary
    write_hw_platform create_bd_design apply_bd_automation connect_bd_intf_net connect_bd_net
    assign_bd_address validate_bd_design save_bd_design current_fileset}
set impl_dir $work/impl_1
file mkdir $impl_dir
set fake_ip $work/ip
file mkdir $fake_ip
close [open $fake_ip/component.xml w]
close [open $impl_dir/zt_bd_wrapper.bit w]
# Stand-ins that return values: object names pass through so the recorded
# connections read as "cell/pin".
set viv_preamble [string map [list @IMPL@ $impl_dir] {
    proc create_bd_cell {args} { lappend ::calls [linsert $args 0 create_bd_cell]; return [lindex $args end] }
    foreach p {get_bd_pins get_bd_intf_pins get_bd_addr_spaces get_bd_addr_segs get_files get_runs get_bd_cells} {
        proc $p {args} { return [lindex $args end] }
    }
    proc current_project {args} { return prj }
    proc make_wrapper {args} { return wrapper.v }
    proc get_timing_paths {args} { return path }
    proc set_property {args} { lappend ::calls [linsert $args 0 set_property]; return {} }
    proc get_property {name obj} {
        switch -- $name { PROGRESS { return 100% } DIRECTORY { return @IMPL@ } SLACK { return 0.5 } }
        return {}
    }
}]
set bitstream_tcl [file join $root hls vivado build_bitstream.tcl]

# The m_axi bundles of the HLS top, from its pragmas.
set fh [open [file join $root hls zt_core.cpp]]
set src [read $fh]
close $fh
set src [string map [list "\\\n" " "] $src]
set bundles {}
foreach {- b} [regexp -all -inline {mode\s*=\s*m_axi[^\n]*?bundle\s*=\s*(\w+)} $src] { lappend bundles $b }
check {[llength $bundles] == 4} "the HLS top has 4 m_axi bundles: $bundles"

# Every DATAFLOW process (a ZT_PROCESS call) and the region itself stay
# functions of their own: INLINE off first thing in the body.
set processes [lsort -unique [concat zt_core_dataflow \
    [lmap {- f} [regexp -all -inline {ZT_PROCESS\(\s*(\w+)\(} $src] {set f}]]]
set inline_off {}
foreach f $processes {
    set re [format {void\s+%s\s*\([^)]*\)\s*\{\s*#pragma\s+HLS\s+INLINE\s+off} $f]
    if {[regexp $re $src]} {
        lappend inline_off $f
    }
}
check {[llength $processes] >= 10} "the DATAFLOW region has [llength $processes] functions: $processes"
check {$inline_off eq $processes} \
    "INLINE off in every DATAFLOW process (missing: [lmap f $processes {expr {$f in $inline_off ? [continue] : $f}}])"

# LOOP_TRIPCOUNT of each loop = its trip count at the smallest (16x16), largest
# (2048x2048) and typical (640x480) frame.
proc trips {label w h} {
    switch -- $label {
        READ_LINES - WRITE_LINES - DRAIN_LINES { return $h }
        READ_BEATS { return [expr {($w + 7) / 8}] }
        UNPACK - PACK_BLUR - PACK_U16 - POLAR { return [expr {$w * $h}] }
        VBLUR { return [expr {($h + 3) * $w}] }
        HBLUR { return [expr {$h * ($w + 3)}] }
        GRAD { return [expr {($h + 1) * ($w + 1)}] }
    }
    return -2
}
set counted {}
foreach {- label lmin lmax lavg} [regexp -all -inline \
        {(\w+):\s*for\s*\([^\n]*\{\s*(?:#pragma HLS PIPELINE[^\n]*\s*)?#pragma HLS LOOP_TRIPCOUNT min = (\d+) max = (\d+) avg = (\d+)} $src] {
    lappend counted $label
    if {$label in {WRITE_BEATS DRAIN_BEATS}} {
        # one writer function for the 8-bit and the 16-bit planes
        set want [list [expr {(16 + 7) / 8}] [expr {(2 * 2048 + 7) / 8}] [expr {(2 * 640 + 7) / 8}]]
    } else {
        set want [list [trips $label 16 16] [trips $label 2048 2048] [trips $label 640 480]]
    }
    check {[list $lmin $lmax $lavg] eq $want} "LOOP_TRIPCOUNT of $label: min/max/avg $lmin/$lmax/$lavg, loop runs $want"
}
check {[llength $counted] == 13} "13 loops have a LOOP_TRIPCOUNT: $counted"

# The HP port of each m_axi bundle (zt_bd.tcl): one master per port.
set hp_of {gmem_src 0 gmem_mag 1 gmem_blur 2 gmem_theta 3}
check {[lsort [dict keys $hp_of]] eq [lsort $bundles]} "every m_axi bundle has an HP port of its own"
foreach {board part name mhz ddr} {snickerdoodle xc7z010clg400-1 zynqtag-snickerdoodle 100 512
                                   black xc7z020clg400-3 zynqtag-snickerdoodle-black 150 1024} {
    set out $work/viv-$board
    set c [dry_run $bitstream_tcl [list ZT_BOARD $board ZT_CLOCK_MHZ $mhz ZT_IP_DIR $fake_ip \
        ZT_OUT $out] $viv_stubs $viv_preamble]
    check {[lindex $c 0 0] ne "ERROR"} "$board: build_bitstream.tcl runs: [lindex $c 0]"
    if {$board eq "snickerdoodle"} { set c_board $c }
    set cp [lindex [calls_of $c create_project] 0]
    check {[lsearch -exact $cp $part] >= 0} "$board: project part $part"
    check {[file exists $out/$name.bit]} "$board: writes $name.bit (DT overlays load $name.bit.bin)"
    check {[has_call $c write_hw_platform]} "$board: exports the hardware (.xsa)"

    # PS7 configuration
    set ps7 {}
    foreach s [calls_of $c set_property] {
        if {[lindex $s 1] eq "-dict" && [lindex $s 3] eq "ps7"} { set ps7 [dict merge $ps7 [lindex $s 2]] }
    }
    set want [list CONFIG.PCW_USE_M_AXI_GP0 1 CONFIG.PCW_USE_FABRIC_INTERRUPT 1 \
        CONFIG.PCW_IRQ_F2P_INTR 1 CONFIG.PCW_EN_CLK0_PORT 1 CONFIG.PCW_FPGA0_PERIPHERAL_FREQMHZ $mhz \
        CONFIG.PCW_GPIO_EMIO_GPIO_ENABLE 1 CONFIG.PCW_GPIO_EMIO_GPIO_IO 1 \
        CONFIG.PCW_UIPARAM_DDR_MEMORY_TYPE {LPDDR 2} CONFIG.PCW_UIPARAM_DDR_BUS_WIDTH {32 Bit} \
        CONFIG.PCW_UIPARAM_DDR_DEVICE_CAPACITY "[expr {$ddr * 8}] MBits" \
        CONFIG.PCW_UIPARAM_DDR_FREQ_MHZ 400]
    foreach hp {0 1 2 3} {
        lappend want CONFIG.PCW_USE_S_AXI_HP$hp 1 CONFIG.PCW_S_AXI_HP${hp}_DATA_WIDTH 64
    }
    foreach {k v} $want {
        set got [expr {[dict exists $ps7 $k] ? [dict get $ps7 $k] : "(unset)"}]
        check {$got eq $v} "$board: ps7 $k = $v (got $got)"
    }
    check {[lsearch -glob [join [calls_of $c create_bd_cell]] "*zynqtag:hls:zt_core:1.0*"] >= 0} \
        "$board: the block design instantiates zynqtag:hls:zt_core:1.0"

    # Connections, as unordered endpoint pairs
    set nets {}
    foreach n [concat [calls_of $c connect_bd_intf_net] [calls_of $c connect_bd_net]] {
        lappend nets [lrange $n 1 end]
    }
    proc connected {nets a b} {
        foreach n $nets {
            if {[lsearch -exact $n $a] >= 0 && [lsearch -exact $n $b] >= 0} { return 1 }
        }
        return 0
    }
    check {[connected $nets ps7/M_AXI_GP0 pc_ctrl/S_AXI] && \
           [connected $nets pc_ctrl/M_AXI zt_core_0/s_axi_control]} \
        "$board: control port on M_AXI_GP0 through a protocol converter"
    set cells [join [calls_of $c create_bd_cell]]
    check {[string first smartconnect $cells] < 0 && [string first axi_interconnect $cells] < 0} \
        "$board: no crossbar (SmartConnect or AXI Interconnect) in the design"
    foreach {b hp} $hp_of {
        check {[connected $nets zt_core_0/m_axi_$b pc_hp$hp/S_AXI] && \
               [connected $nets pc_hp$hp/M_AXI ps7/S_AXI_HP$hp]} \
            "$board: m_axi_$b onto S_AXI_HP$hp through its own AXI4-to-AXI3 converter"
    }
    check {[connected $nets zt_core_0/interrupt ps7/IRQ_F2P]} "$board: interrupt on IRQ_F2P"
    foreach p {ps7/M_AXI_GP0_ACLK ps7/S_AXI_HP0_ACLK ps7/S_AXI_HP1_ACLK ps7/S_AXI_HP2_ACLK
               ps7/S_AXI_HP3_ACLK zt_core_0/ap_clk pc_ctrl/aclk pc_hp0/aclk pc_hp1/aclk
               pc_hp2/aclk pc_hp3/aclk} {
        check {[connected $nets ps7/FCLK_CLK0 $p]} "$board: FCLK_CLK0 clocks $p"
    }
    check {[connected $nets rst_fclk0/peripheral_aresetn zt_core_0/ap_rst_n]} \
        "$board: ap_rst_n from the FCLK0 reset"
    check {[connected $nets ps7/GPIO_O rst_gpio_or/Op1] && [connected $nets ps7/GPIO_T rst_gpio_or/Op2] \
           && [connected $nets rst_gpio_or/Res rst_fclk0/aux_reset_in]} \
        "$board: EMIO GPIO\[0\] (O or T) is the driver's reset, into aux_reset_in"
    set all_reset 1
    foreach pc {pc_ctrl pc_hp0 pc_hp1 pc_hp2 pc_hp3} {
        if {![connected $nets rst_fclk0/interconnect_aresetn $pc/aresetn]} { set all_reset 0 }
    }
    check {$all_reset} "$board: the converters reset with the core"

    # Addresses
    set ctrl_ok 0
    set hp_seen {}
    foreach a [calls_of $c assign_bd_address] {
        if {[lsearch -exact $a zt_core_0/s_axi_control/Reg] >= 0 && \
            [lsearch -exact $a 0x43C00000] >= 0} { set ctrl_ok 1 }
        foreach {b hp} $hp_of {
            if {[lsearch -exact $a ps7/S_AXI_HP$hp/HP${hp}_DDR_LOWOCM] >= 0 && \
                [lsearch -exact $a zt_core_0/Data_m_axi_$b] >= 0 && \
                [lsearch -exact $a ${ddr}M] >= 0 && [lsearch -exact $a 0x00000000] >= 0} {
                lappend hp_seen $b
            }
        }
    }
    check {$ctrl_ok} "$board: control registers at 0x43C00000"
    check {[lsort $hp_seen] eq [lsort $bundles]} \
        "$board: every master sees the board's $ddr MB of DDR from 0 through its HP port ($hp_seen)"
}

# A Snickerdoodle sold with 1 GB: ZT_DDR_MB widens every master's window.
set c [dry_run $bitstream_tcl [list ZT_IP_DIR $fake_ip ZT_OUT $work/viv-1g ZT_DDR_MB 1024] \
    $viv_stubs $viv_preamble]
set wide 0
foreach a [calls_of $c assign_bd_address] {
    if {[lsearch -exact $a 1024M] >= 0} { incr wide }
}
check {$wide == 4} "ZT_DDR_MB=1024: all 4 masters see 1 GB ($wide)"
set c [dry_run $bitstream_tcl [list ZT_IP_DIR $fake_ip ZT_OUT $work/viv-2g ZT_DDR_MB 2048] \
    $viv_stubs $viv_preamble]
check {[lindex $c 0 0] eq "ERROR"} "ZT_DDR_MB=2048 is refused: [lindex $c 0 1]"
# With krtkl's PS7 preset, the preset describes the DDR (nothing here overrides it).
close [open $work/preset.tcl w]
set c [dry_run $bitstream_tcl [list ZT_IP_DIR $fake_ip ZT_OUT $work/viv-preset \
    ZT_PS7_PRESET $work/preset.tcl] $viv_stubs $viv_preamble]
check {[string first PCW_UIPARAM_DDR [join [calls_of $c set_property]]] < 0 && \
       [string first PCW_IMPORT_BOARD_PRESET [join [calls_of $c set_property]]] >= 0} \
    "a PS7 preset sets the DDR; the flow's own LPDDR2 settings stay out of its way"

set c [dry_run $bitstream_tcl [list ZT_IP_DIR $work/nowhere ZT_OUT $work/viv-noip] $viv_stubs $viv_preamble]
check {[lindex $c 0 0] eq "ERROR"} "no exported core: a clear error: [lindex $c 0 1]"

# The device-tree overlays name the firmware the bitstream flow must produce.
foreach {dtso name} {zynqtag-snickerdoodle.dtso zynqtag-snickerdoodle
                     zynqtag-snickerdoodle-black.dtso zynqtag-snickerdoodle-black} {
    set path [file join $root devicetree zynq $dtso]
    if {![file exists $path]} {
        check 0 "$dtso exists (the overlay that loads $name.bit.bin)"
        continue
    }
    set fh [open $path]
    set dt [read $fh]
    close $fh
    check {[string first "\"$name.bit.bin\"" $dt] >= 0} "$dtso loads $name.bit.bin"
}

# The device tree describes the core as the block design builds it.
proc read_text {path} {
    set fh [open $path]
    set t [read $fh]
    close $fh
    return $t
}
proc dt_default {text name} {
    if {[regexp "#define\\s+$name\\s+(\[^\n\]+)" $text -> v]} { return [string trim $v] }
    return "(not defined)"
}
set core_dtsi [file join $root devicetree include zynqtag-core.dtsi]
set zynq_dtsi [file join $root devicetree zynq zynqtag-zynq.dtsi]
if {[file exists $core_dtsi] && [file exists $zynq_dtsi]} {
    set core [read_text $core_dtsi]
    set zynq [read_text $zynq_dtsi]
    set reg [dt_default $core ZT_REG]
    check {[string tolower $reg] eq "0x43c00000 0x10000"} \
        "device tree reg ($reg) = the block design's 0x43C00000, 64 KiB"
    set irq [dt_default $core ZT_INTERRUPTS]
    check {[string match "GIC_SPI 29 *" $irq]} \
        "device tree interrupt ($irq) = IRQ_F2P\[0\] = GIC SPI 29"
    set clk [dt_default $core ZT_CLOCKS]
    check {$clk eq "&clkc 15"} "device tree clock ($clk) = FCLK_CLK0 (clkc 15)"
    set rst [dt_default $zynq ZT_RESET_GPIOS]
    check {$rst eq "&gpio0 54 GPIO_ACTIVE_LOW"} \
        "device tree reset-gpios ($rst) = EMIO GPIO\[0\] (gpio0 54), active low"
    set range_ok 0
    foreach a [calls_of $c_board assign_bd_address] {
        if {[lsearch -exact $a 0x43C00000] >= 0 && [lsearch -exact $a 64K] >= 0} { set range_ok 1 }
    }
    check {$range_ok} "the block design maps the registers as 0x43C00000 + 64K"
} else {
    check 0 "devicetree/include/zynqtag-core.dtsi and devicetree/zynq/zynqtag-zynq.dtsi exist"
}

puts "tcl flow dry run: $failures failure(s)"
exit [expr {$failures == 0 ? 0 : 1}]
