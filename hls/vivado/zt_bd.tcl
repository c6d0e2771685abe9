# Block design "zt_bd" for Snickerdoodle (xc7z010clg400-1) and Snickerdoodle
# Black (xc7z020clg400-3): the zynqtag core beside the Zynq processing system.
#
#   PS7 M_AXI_GP0 --SmartConnect--> zt_core s_axi_control   at 0x43C00000 (64 KiB)
#   zt_core m_axi_gmem_{src,blur,mag,theta} --SmartConnect (4:1)--> PS7 S_AXI_HP0 (64-bit)
#   zt_core interrupt --> PS7 IRQ_F2P[0]   (IRQ ID 61 = GIC SPI 29)
#   PS7 FCLK_CLK0 clocks the core, both SmartConnects and both PS ports;
#   FCLK_RESET0_N through a proc_sys_reset gives ap_rst_n.
#   EMIO GPIO[0] (Linux GPIO 54: reset-gpios = <&gpio0 54 GPIO_ACTIVE_LOW>) is
#   the driver's reset line: driven low as an output it holds the core and both
#   SmartConnects in reset (proc_sys_reset aux_reset_in, active low). The line
#   is GPIO_O OR GPIO_T, so a pin nobody drives (an input, T = 1) never resets
#   anything. The core and its interconnects reset together, as AXI requires;
#   only the PS side of HP0 is not reset, so a transaction outstanding there at
#   that moment is lost: the driver's watchdog resets a core that has hung, not
#   one still moving data.
#
# The bitstream is loaded by the Linux FPGA manager after boot, when the board's
# own boot image has set up the PS (DDR, MIO, clocks). The PS7 settings here only
# shape the PL side: which ports exist, their widths, the interrupt and the
# FCLK_CLK0 rate requested. Pass krtkl's PS7 preset (a .tcl or .xml preset file)
# as ps7_preset to make the exported hardware (.xsa) match the board for
# FSBL/device-tree generation too; the bitstream does not depend on it.
#
# Sourced by build_bitstream.tcl, which has the project open with the exported
# core (vendor zynqtag, library hls, zt_core 1.0) in its IP repository.

proc zt_create_bd {fclk_mhz {ps7_preset ""}} {
    create_bd_design zt_bd

    set ps7 [create_bd_cell -type ip -vlnv xilinx.com:ip:processing_system7:5.5 ps7]
    if {$ps7_preset ne ""} {
        set_property CONFIG.PCW_IMPORT_BOARD_PRESET $ps7_preset $ps7
    }
    set_property -dict [list \
        CONFIG.PCW_USE_M_AXI_GP0 {1} \
        CONFIG.PCW_USE_S_AXI_HP0 {1} \
        CONFIG.PCW_S_AXI_HP0_DATA_WIDTH {64} \
        CONFIG.PCW_USE_FABRIC_INTERRUPT {1} \
        CONFIG.PCW_IRQ_F2P_INTR {1} \
        CONFIG.PCW_EN_CLK0_PORT {1} \
        CONFIG.PCW_EN_RST0_PORT {1} \
        CONFIG.PCW_FPGA0_PERIPHERAL_FREQMHZ $fclk_mhz \
        CONFIG.PCW_GPIO_EMIO_GPIO_ENABLE {1} \
        CONFIG.PCW_GPIO_EMIO_GPIO_IO {1} \
    ] $ps7
    apply_bd_automation -rule xilinx.com:bd_rule:processing_system7 \
        -config {make_external "FIXED_IO, DDR" apply_board_preset "0" Master "Disable" Slave "Disable"} \
        $ps7

    set core [create_bd_cell -type ip -vlnv zynqtag:hls:zt_core:1.0 zt_core_0]
    set rst [create_bd_cell -type ip -vlnv xilinx.com:ip:proc_sys_reset:5.0 rst_fclk0]
    set rst_or [create_bd_cell -type ip -vlnv xilinx.com:ip:util_vector_logic:2.0 rst_gpio_or]
    set_property -dict [list CONFIG.C_OPERATION {or} CONFIG.C_SIZE {1}] $rst_or
    set sc_ctrl [create_bd_cell -type ip -vlnv xilinx.com:ip:smartconnect:1.0 sc_ctrl]
    set_property -dict [list CONFIG.NUM_SI {1} CONFIG.NUM_MI {1}] $sc_ctrl
    set sc_hp [create_bd_cell -type ip -vlnv xilinx.com:ip:smartconnect:1.0 sc_hp]
    set_property -dict [list CONFIG.NUM_SI {4} CONFIG.NUM_MI {1}] $sc_hp

    # Control: GP0 (AXI3 master) to the core's AXI4-Lite slave.
    connect_bd_intf_net [get_bd_intf_pins ps7/M_AXI_GP0] [get_bd_intf_pins sc_ctrl/S00_AXI]
    connect_bd_intf_net [get_bd_intf_pins sc_ctrl/M00_AXI] [get_bd_intf_pins zt_core_0/s_axi_control]

    # Data: the core's four AXI4 masters merged onto HP0 (AXI3, 16-beat bursts).
    set i 0
    foreach bundle {gmem_src gmem_blur gmem_mag gmem_theta} {
        connect_bd_intf_net [get_bd_intf_pins zt_core_0/m_axi_$bundle] \
            [get_bd_intf_pins sc_hp/S0${i}_AXI]
        incr i
    }
    connect_bd_intf_net [get_bd_intf_pins sc_hp/M00_AXI] [get_bd_intf_pins ps7/S_AXI_HP0]

    # One clock domain: FCLK_CLK0.
    set clk [get_bd_pins ps7/FCLK_CLK0]
    connect_bd_net $clk [get_bd_pins ps7/M_AXI_GP0_ACLK] [get_bd_pins ps7/S_AXI_HP0_ACLK] \
        [get_bd_pins zt_core_0/ap_clk] [get_bd_pins sc_ctrl/aclk] [get_bd_pins sc_hp/aclk] \
        [get_bd_pins rst_fclk0/slowest_sync_clk]
    connect_bd_net [get_bd_pins ps7/FCLK_RESET0_N] [get_bd_pins rst_fclk0/ext_reset_in]
    # Driver reset: EMIO GPIO[0] low as an output (GPIO_O = 0, GPIO_T = 0).
    connect_bd_net [get_bd_pins ps7/GPIO_O] [get_bd_pins rst_gpio_or/Op1] [get_bd_pins ps7/GPIO_I]
    connect_bd_net [get_bd_pins ps7/GPIO_T] [get_bd_pins rst_gpio_or/Op2]
    connect_bd_net [get_bd_pins rst_gpio_or/Res] [get_bd_pins rst_fclk0/aux_reset_in]
    connect_bd_net [get_bd_pins rst_fclk0/peripheral_aresetn] [get_bd_pins zt_core_0/ap_rst_n]
    connect_bd_net [get_bd_pins rst_fclk0/interconnect_aresetn] \
        [get_bd_pins sc_ctrl/aresetn] [get_bd_pins sc_hp/aresetn]

    # ap_done interrupt: IRQ_F2P[0] (the only fabric interrupt) = GIC SPI 29.
    connect_bd_net [get_bd_pins zt_core_0/interrupt] [get_bd_pins ps7/IRQ_F2P]

    # Addresses: the registers where the device tree puts them; the masters see DDR.
    assign_bd_address -offset 0x43C00000 -range 64K \
        -target_address_space [get_bd_addr_spaces ps7/Data] \
        [get_bd_addr_segs zt_core_0/s_axi_control/Reg]
    foreach bundle {gmem_src gmem_blur gmem_mag gmem_theta} {
        assign_bd_address -target_address_space [get_bd_addr_spaces zt_core_0/Data_m_axi_$bundle] \
            [get_bd_addr_segs ps7/S_AXI_HP0/HP0_DDR_LOWOCM]
    }

    validate_bd_design
    save_bd_design
}
