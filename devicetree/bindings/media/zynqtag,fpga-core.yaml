# SPDX-License-Identifier: (GPL-2.0-only OR BSD-2-Clause)
%YAML 1.2
---
$id: http://devicetree.org/schemas/media/zynqtag,fpga-core.yaml#
$schema: http://devicetree.org/meta-schemas/core.yaml#

title: zynqtag AprilTag pixel-front core (Gaussian blur, gradient magnitude and theta)

maintainers:
  - zynqtag developers <zynqtag@example.invalid>

description: |
  A Vitis HLS core in the programmable logic of a Zynq-7000 (Snickerdoodle,
  Snickerdoodle Black) that reads an 8-bit grey frame from memory through an
  AXI4 master and writes the blurred image, the gradient magnitude plane and
  the gradient theta plane back in one pass. Software programs it through an
  AXI4-Lite register block (ap_ctrl_hs handshake, the map in the project's
  include/zynqtag/regs.h, 0x88 bytes, with read-only IDENT and VERSION
  registers) and learns of completion by one level-high interrupt
  (ap_done). Linux drives it as a V4L2 mem2mem device.

  The core's node belongs under the FPGA region that programs its
  bitstream (fpga-region binding): a register access before the PL is
  programmed hangs the bus, and the region creates its children only after
  programming.

  On a Snickerdoodle the core's control port sits on M_AXI_GP0 at 0x43c00000,
  its masters on S_AXI_HP0 (not cache coherent, so no dma-coherent), its
  interrupt on IRQ_F2P[0] (GIC SPI 29) and its clock is FCLK0.

  The "zynqtag,model" compatible selects a register-level model of the core
  inside the driver, for test benches without an FPGA (the QEMU virt
  machine). The model computes in software what the core computes; the node
  still names a register window (the driver must not access it), an
  interrupt and a clock, so that the driver's probe path is the same.

properties:
  compatible:
    enum:
      - zynqtag,fpga-core-1.0   # the HLS core, register map of regs.h
      - zynqtag,model           # the driver's model of the core (no hardware)

  reg:
    maxItems: 1
    description:
      The AXI4-Lite control window. The register block spans 0x80 bytes;
      Vivado's address editor assigns an AXI4-Lite slave a 64 KiB window,
      which is what the overlays use.

  interrupts:
    maxItems: 1
    description: ap_done of the core (interrupt output of the s_axilite port),
      level high.

  clocks:
    maxItems: 1

  clock-names:
    items:
      - const: ap_clk

  assigned-clocks:
    maxItems: 1
    description: ap_clk again, so that assigned-clock-rates sets it.

  assigned-clock-rates:
    maxItems: 1
    description: |
      The rate of ap_clk, in Hz, the bitstream was built (timing-closed)
      for; FCLK0 is set to it before the driver probes, and the driver
      refuses an ap_clk faster than it. Required for the core.

  reset-gpios:
    maxItems: 1
    description: |
      GPIO wired to the core's active-low ap_rst_n (an EMIO GPIO into the
      proc_sys_reset of the block design); asserted holds the core in
      reset. Required for the core, because the HLS block has no soft reset: a
      core that hangs or finishes after the driver's timeout can only be
      brought back by this pin (without it the driver disables the device
      at the first such timeout). Optional for the model.

  zynqtag,max-width:
    $ref: /schemas/types.yaml#/definitions/uint32
    minimum: 16
    maximum: 2048
    default: 2048
    description:
      Widest frame, in pixels, the core was synthesised for (the size of its
      line buffers). Software clamps frame widths to it.

  zynqtag,max-height:
    $ref: /schemas/types.yaml#/definitions/uint32
    minimum: 16
    maximum: 2048
    default: 2048
    description: Tallest frame, in lines, the core was synthesised for.

  zynqtag,axi-data-width:
    $ref: /schemas/types.yaml#/definitions/uint32
    enum: [64]
    default: 64
    description:
      Data width in bits of the core's AXI4 master ports. It fixes the beat
      (8 bytes), hence the alignment of plane addresses and strides. Only
      64 exists; a core synthesised otherwise needs a new compatible.

required:
  - compatible
  - reg
  - interrupts
  - clocks
  - clock-names

allOf:
  - if:
      properties:
        compatible:
          contains:
            const: zynqtag,fpga-core-1.0
    then:
      required:
        - reset-gpios
        - assigned-clocks
        - assigned-clock-rates

additionalProperties: false

examples:
  - |
    #include <dt-bindings/gpio/gpio.h>
    #include <dt-bindings/interrupt-controller/arm-gic.h>

    zynqtag@43c00000 {
        compatible = "zynqtag,fpga-core-1.0";
        reg = <0x43c00000 0x10000>;
        interrupts = <GIC_SPI 29 IRQ_TYPE_LEVEL_HIGH>;
        clocks = <&clkc 15>;
        clock-names = "ap_clk";
        assigned-clocks = <&clkc 15>;
        assigned-clock-rates = <100000000>;
        reset-gpios = <&gpio0 54 GPIO_ACTIVE_LOW>;
        zynqtag,max-width = <2048>;
        zynqtag,max-height = <2048>;
        zynqtag,axi-data-width = <64>;
    };
