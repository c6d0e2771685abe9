# Block design "zt_bd" for Snickerdoodle (xc7z010clg400-1) and Snickerdoodle
# Black (xc7z020clg400-3): the zynqtag core beside the Zynq processing system.
#
#   PS7 M_AXI_GP0 (AXI3) --protocol converter--> zt_core s_axi_control (AXI4-Lite)
#                                                 at 0x43C00000 (64 KiB)
#   zt_core m_axi_gmem_src   --AXI4-to-AXI3 converter--> PS7 S_AXI_HP0 (64-bit)
#   zt_core m_axi_gmem_mag   --AXI4-to-AXI3 converter--> PS7 S_AXI_HP1 (64-bit)
#   zt_core m_axi_gmem_blur  --AXI4-to-AXI3 converter--> PS7 S_AXI_HP2 (64-bit)
#   zt_core m_axi_gmem_theta --AXI4-to-AXI3 converter--> PS7 S_AXI_HP3 (64-bit)
#   zt_core interrupt --> PS7 IRQ_F2P[0]   (IRQ ID 61 = GIC SPI 29)
#   PS7 FCLK_CLK0 clocks the core, the converters and every PS port;
#   FCLK_RESET0_N through a proc_sys_reset gives ap_rst_n.
#
# One master per HP port, no crossbar: the core has four masters (one per
# plane) and the PS7 four HP ports, so each master gets a port of its own
# behind an AXI protocol converter (AXI4 to AXI3; the core's bursts are at
# most 16 beats, which AXI3 carries unsplit). That is the cheapest correct
# connection (no arbitration, no address decode, no data-width conversion) and
# each plane keeps its own read or write path into the PS. A SmartConnect or
# an AXI Interconnect 4:1 onto one HP port would cost 1,000-3,000 LUT more for
# nothing the core needs (docs/hls.md, resource budget). HP0/HP1 and HP2/HP3
# each share a port of the DDR controller; the reader (1 byte a pixel) and the
# magnitude writer (2) are on one pair, the blur (1) and theta (2) writers on
# the other, so each pair carries 3 bytes a pixel.
#
# Every master sees all of the board's DDR: the HP ports' DDR window follows
# the PS7's DDR setting, and the address range of each master is set to the
# board's memory explicitly (Snickerdoodle: 512 MB, Snickerdoodle Black: 1 GB,
# both 32-bit LPDDR2 at 400 MHz, krtkl's Snickerdoodle Book, hardware
# architecture, table 1.1; ddr_mb overrides it for the boards sold with more).
# Without krtkl's PS7 preset the PS7 is told that memory (LPDDR2, 32 bits,
# 400 MHz, the board's size), so the window, and the .xsa, describe the board.
#
#   EMIO GPIO[0] (Linux GPIO 54: reset-gpios = <&gpio0 54 GPIO_ACTIVE_LOW>) is
#   the driver's reset line: driven low as an output it holds the core and the
#   converters in reset (proc_sys_reset aux_reset_in, active low). The line
#   is GPIO_O OR GPIO_T, so a pin nobody drives (an input, T = 1) never resets
#   anything. The core and its converters reset together, as AXI requires;
#   only the PS side of the HP ports is not reset, so a transaction outstanding
#   there at that moment is lost: the driver's watchdog resets a core that has
#   hung, not one still moving data.
#
# The bitstream is loaded by the Linux FPGA manager after boot, when the board's
# own boot image has set up the PS (DDR, MIO, clocks). The PS7 settings here only
# shape the PL side: which ports exist, their widths, the interrupt, the
# FCLK_CLK0 rate requested and the DDR window. Pass krtkl's PS7 preset (a .tcl or
# .xml preset file) as ps7_preset to make the exported hardware (.xsa) match the
# board for FSBL/device-tree generation too; the bitstream does not depend on it.
#
# Sourced by build_bitstream.tcl, which has the project open with the exported
# core (vendor zynqtag, library hls, zt_core 1.0) in its IP repository.

# The plane of each m_axi bundle and the HP port it gets.
set zt_hp_ports {gmem_src 0 gmem_mag 1 gmem_blur 2 gmem_theta 3}

proc zt_create_bd {fclk_mhz ddr_mb {ps7_preset ""}} {
    global zt_hp_ports
    if {$ddr_mb != 512 && $ddr_mb != 1024} {
        error "DDR of $ddr_mb MB: the Snickerdoodle boards have 512 MB or 1 GB"
    }
    create_bd_design zt_bd

    set ps7 [create_bd_cell -type ip -vlnv xilinx.com:ip:processing_system7:5.5 ps7]
    if {$ps7_preset ne ""} {
        set_property CONFIG.PCW_IMPORT_BOARD_PRESET $ps7_preset $ps7
    } else {
        # The board's memory (krtkl): one 32-bit LPDDR2 device, 400 MHz.
        set_property -dict [list \
            CONFIG.PCW_UIPARAM_DDR_MEMORY_TYPE {LPDDR 2} \
            CONFIG.PCW_UIPARAM_DDR_PARTNO {Custom} \
            CONFIG.PCW_UIPARAM_DDR_BUS_WIDTH {32 Bit} \
            CONFIG.PCW_UIPARAM_DDR_DRAM_WIDTH {32 Bits} \
            CONFIG.PCW_UIPARAM_DDR_DEVICE_CAPACITY [expr {$ddr_mb * 8}]\ MBits \
            CONFIG.PCW_UIPARAM_DDR_FREQ_MHZ {400} \
        ] $ps7
    }
    set ps7_cfg [list \
        CONFIG.PCW_USE_M_AXI_GP0 {1} \
        CONFIG.PCW_USE_FABRIC_INTERRUPT {1} \
        CONFIG.PCW_IRQ_F2P_INTR {1} \
        CONFIG.PCW_EN_CLK0_PORT {1} \
        CONFIG.PCW_EN_RST0_PORT {1} \
        CONFIG.PCW_FPGA0_PERIPHERAL_FREQMHZ $fclk_mhz \
        CONFIG.PCW_GPIO_EMIO_GPIO_ENABLE {1} \
        CONFIG.PCW_GPIO_EMIO_GPIO_IO {1}]
    foreach {bundle hp} $zt_hp_ports {
        lappend ps7_cfg CONFIG.PCW_USE_S_AXI_HP$hp {1} CONFIG.PCW_S_AXI_HP${hp}_DATA_WIDTH {64}
    }
    set_property -dict $ps7_cfg $ps7
    apply_bd_automation -rule xilinx.com:bd_rule:processing_system7 \
        -config {make_external "FIXED_IO, DDR" apply_board_preset "0" Master "Disable" Slave "Disable"} \
        $ps7

    set core [create_bd_cell -type ip -vlnv zynqtag:hls:zt_core:1.0 zt_core_0]
    set rst [create_bd_cell -type ip -vlnv xilinx.com:ip:proc_sys_reset:5.0 rst_fclk0]
    set rst_or [create_bd_cell -type ip -vlnv xilinx.com:ip:util_vector_logic:2.0 rst_gpio_or]
    set_property -dict [list CONFIG.C_OPERATION {or} CONFIG.C_SIZE {1}] $rst_or
    # The converters take their protocols from the interfaces they connect.
    set converters [list pc_ctrl]
    create_bd_cell -type ip -vlnv xilinx.com:ip:axi_protocol_converter:2.1 pc_ctrl
    foreach {bundle hp} $zt_hp_ports {
        create_bd_cell -type ip -vlnv xilinx.com:ip:axi_protocol_converter:2.1 pc_hp$hp
        lappend converters pc_hp$hp
    }

    # Control: GP0 (AXI3 master) to the core's AXI4-Lite slave.
    connect_bd_intf_net [get_bd_intf_pins ps7/M_AXI_GP0] [get_bd_intf_pins pc_ctrl/S_AXI]
    connect_bd_intf_net [get_bd_intf_pins pc_ctrl/M_AXI] [get_bd_intf_pins zt_core_0/s_axi_control]

    # Data: each AXI4 master onto its own HP port (AXI3, 16-beat bursts).
    foreach {bundle hp} $zt_hp_ports {
        connect_bd_intf_net [get_bd_intf_pins zt_core_0/m_axi_$bundle] \
            [get_bd_intf_pins pc_hp$hp/S_AXI]
        connect_bd_intf_net [get_bd_intf_pins pc_hp$hp/M_AXI] [get_bd_intf_pins ps7/S_AXI_HP$hp]
    }

    # One clock domain: FCLK_CLK0.
    set clocked [list [get_bd_pins ps7/M_AXI_GP0_ACLK] [get_bd_pins zt_core_0/ap_clk] \
        [get_bd_pins rst_fclk0/slowest_sync_clk]]
    foreach {bundle hp} $zt_hp_ports { lappend clocked [get_bd_pins ps7/S_AXI_HP${hp}_ACLK] }
    foreach pc $converters { lappend clocked [get_bd_pins $pc/aclk] }
    connect_bd_net [get_bd_pins ps7/FCLK_CLK0] {*}$clocked
    connect_bd_net [get_bd_pins ps7/FCLK_RESET0_N] [get_bd_pins rst_fclk0/ext_reset_in]
    # Driver reset: EMIO GPIO[0] low as an output (GPIO_O = 0, GPIO_T = 0).
    connect_bd_net [get_bd_pins ps7/GPIO_O] [get_bd_pins rst_gpio_or/Op1] [get_bd_pins ps7/GPIO_I]
    connect_bd_net [get_bd_pins ps7/GPIO_T] [get_bd_pins rst_gpio_or/Op2]
    connect_bd_net [get_bd_pins rst_gpio_or/Res] [get_bd_pins rst_fclk0/aux_reset_in]
    connect_bd_net [get_bd_pins rst_fclk0/peripheral_aresetn] [get_bd_pins zt_core_0/ap_rst_n]
    set resets {}
    foreach pc $converters { lappend resets [get_bd_pins $pc/aresetn] }
    connect_bd_net [get_bd_pins rst_fclk0/interconnect_aresetn] {*}$resets

    # ap_done interrupt: IRQ_F2P[0] (the only fabric interrupt) = GIC SPI 29.
    connect_bd_net [get_bd_pins zt_core_0/interrupt] [get_bd_pins ps7/IRQ_F2P]

    # Addresses: the registers where the device tree puts them; each master sees
    # the board's whole DDR from bus address 0 (the core's m_axi ports have no
    # offset register: the plane addresses are the bus addresses the driver
    # writes to SRC_ADDR..THETA_ADDR).
    assign_bd_address -offset 0x43C00000 -range 64K \
        -target_address_space [get_bd_addr_spaces ps7/Data] \
        [get_bd_addr_segs zt_core_0/s_axi_control/Reg]
    foreach {bundle hp} $zt_hp_ports {
        assign_bd_address -offset 0x00000000 -range ${ddr_mb}M \
            -target_address_space [get_bd_addr_spaces zt_core_0/Data_m_axi_$bundle] \
            [get_bd_addr_segs ps7/S_AXI_HP$hp/HP${hp}_DDR_LOWOCM]
    }

    validate_bd_design
    save_bd_design
}
