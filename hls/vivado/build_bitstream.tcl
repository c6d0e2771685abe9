# Vivado batch flow: block design, synthesis, implementation, bitstream, for
# Snickerdoodle or Snickerdoodle Black (Vivado 2022.2 or later).
#
#   vivado -mode batch -source vivado/build_bitstream.tcl      (or: make -C hls bitstream)
#
# Environment:
#   ZT_BOARD       snickerdoodle (xc7z010clg400-1, default) | black (xc7z020clg400-3)
#   ZT_CLOCK_MHZ   FCLK_CLK0 as the PS7 is asked for it: 100 (default) or 150; the
#                  IO PLL's integer dividers give 100 and 1000/7 = 142.86 MHz
#   ZT_DDR_MB      the board's DDR: 512 (Snickerdoodle, default there) or 1024
#                  (Snickerdoodle Black, default there; or a board with more)
#   ZT_IP_DIR      the exported core (run_hls.tcl's solution .../impl/ip)   required
#   ZT_OUT         output folder                                            default hls/build
#   ZT_PS7_PRESET  optional PS7 preset file from krtkl (see zt_bd.tcl)
#   ZT_JOBS        parallel runs                                            default 2
# Output in ZT_OUT: zynqtag-<board>.bit, zynqtag-<board>.xsa, and the reports
# zynqtag-<board>-utilization.rpt / -timing.rpt (make_bitbin.sh then makes the
# .bit.bin the FPGA manager loads).

proc env_or {name default} {
    if {[info exists ::env($name)] && $::env($name) ne ""} { return $::env($name) }
    return $default
}

set here [file dirname [file normalize [info script]]]
set board [env_or ZT_BOARD snickerdoodle]
set mhz [env_or ZT_CLOCK_MHZ 100]
set ip_dir [env_or ZT_IP_DIR ""]
set out [file normalize [env_or ZT_OUT [file join [file dirname $here] build]]]
set preset [env_or ZT_PS7_PRESET ""]
set jobs [env_or ZT_JOBS 2]

switch -- $board {
    snickerdoodle { set part xc7z010clg400-1; set name zynqtag-snickerdoodle; set ddr 512 }
    black         { set part xc7z020clg400-3; set name zynqtag-snickerdoodle-black; set ddr 1024 }
    default       { error "ZT_BOARD=$board: use snickerdoodle or black" }
}
set ddr [env_or ZT_DDR_MB $ddr]
switch -- $mhz {
    100     { set actual_mhz 100.0 }
    150     { set actual_mhz [expr {1000.0 / 7}] }
    default { error "ZT_CLOCK_MHZ=$mhz: use 100 or 150 (which the PS7 makes 142.86 MHz)" }
}
if {$ip_dir eq "" || ![file exists [file join $ip_dir component.xml]]} {
    error "ZT_IP_DIR='$ip_dir' holds no exported core (component.xml): run make -C hls ip first"
}

file mkdir $out
create_project -force $name [file join $out vivado-$name] -part $part
set_property ip_repo_paths [list [file normalize $ip_dir]] [current_project]
update_ip_catalog

source [file join $here zt_bd.tcl]
zt_create_bd $mhz $ddr $preset
# The rate the PS7 will really give FCLK_CLK0 (integer dividers of the IO PLL).
set act [get_property CONFIG.PCW_ACT_FPGA0_PERIPHERAL_FREQMHZ [get_bd_cells ps7]]
if {$act ne "" && abs($act - $actual_mhz) > 0.01} {
    error "FCLK_CLK0: the PS7 gives $act MHz, not the [format %.2f $actual_mhz] MHz this flow budgets"
}

set bd [get_files zt_bd.bd]
generate_target all $bd
set wrapper [make_wrapper -files $bd -top]
add_files -norecurse $wrapper
set_property top zt_bd_wrapper [current_fileset]
update_compile_order -fileset sources_1

launch_runs impl_1 -to_step write_bitstream -jobs $jobs
wait_on_run impl_1
if {[get_property PROGRESS [get_runs impl_1]] ne "100%"} {
    error "implementation of $name did not finish: see [get_property DIRECTORY [get_runs impl_1]]"
}

open_run impl_1
report_utilization -file [file join $out $name-utilization.rpt]
report_timing_summary -file [file join $out $name-timing.rpt]
if {[get_property SLACK [get_timing_paths -max_paths 1 -nworst 1 -setup]] < 0} {
    puts "WARNING: $name misses timing at [format %.2f $actual_mhz] MHz, see $name-timing.rpt"
}
file copy -force [file join [get_property DIRECTORY [get_runs impl_1]] zt_bd_wrapper.bit] \
    [file join $out $name.bit]
write_hw_platform -fixed -include_bit -force [file join $out $name.xsa]
puts "bitstream: [file join $out $name.bit]"
