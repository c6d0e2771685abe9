# zynqtag HLS core: the Xilinx flows. `make test` never needs any of this; the
# C simulation without the tools is `make hls-csim` at the top level.
#
#   make -C hls ip          Vitis HLS: C simulation, synthesis, IP export
#   make -C hls cosim       Vitis HLS: C/RTL co-simulation as well
#   make -C hls bitstream   the above, then Vivado (block design, implementation)
#                           and bootgen: build/zynqtag-<board>.bit.bin
#   make -C hls csim        the g++ C simulation (= make hls-csim at the top)
#
# Variables: BOARD=snickerdoodle (xc7z010clg400-1, default) | black (xc7z020clg400-3)
#            CLOCK_MHZ=100 (default) | 150 (the PS7 makes it 1000/7 = 142.86 MHz)
#            CSIM=1|0   OUT=build   JOBS=2
#            PS7_PRESET=<krtkl PS7 preset file> (optional, see vivado/zt_bd.tcl)
#            DDR_MB=512|1024 (default: the board's, 512 Snickerdoodle, 1024 Black)

BOARD      ?= snickerdoodle
CLOCK_MHZ  ?= 100
CSIM       ?= 1
OUT        ?= build
JOBS       ?= 2
PS7_PRESET ?=
DDR_MB     ?=

ifeq ($(BOARD),snickerdoodle)
NAME := zynqtag-snickerdoodle
else ifeq ($(BOARD),black)
NAME := zynqtag-snickerdoodle-black
else
$(error BOARD=$(BOARD): use snickerdoodle (xc7z010clg400-1) or black (xc7z020clg400-3))
endif

OUT_ABS  := $(abspath $(OUT))
IP_DIR   := $(OUT_ABS)/zt_core_$(BOARD)/solution_$(CLOCK_MHZ)mhz/impl/ip
IP_STAMP := $(IP_DIR)/component.xml
BIT      := $(OUT_ABS)/$(NAME).bit
BITBIN   := $(OUT_ABS)/$(NAME).bit.bin
HLS_SRC  := zt_core.cpp zt_core.hpp zt_core_config.hpp run_hls.tcl \
            ../include/zynqtag/pixel.h ../include/zynqtag/regs.h

.PHONY: all ip cosim bitstream csim need-vitis need-bitstream-tools need-tb clean help
all: help

help:
	@sed -n '1,14p' Makefile | sed 's/^# \{0,1\}//'

# --- what is missing, said plainly ---------------------------------------------
# Every missing tool is named (not just the first), with where it comes from.
define need_tools
	@missing=""; for t in $(1); do found=""; \
	  for alt in $$(echo $$t | tr '/' ' '); do command -v $$alt >/dev/null 2>&1 && found=1; done; \
	  [ -n "$$found" ] || missing="$$missing $$t"; done; \
	if [ -n "$$missing" ]; then \
	  echo "make -C hls $(2): not on PATH:$$missing"; \
	  echo "  vitis_hls or vitis-run: AMD Vitis HLS 2022.2 or later with Zynq-7000 device support;"; \
	  echo "             source <install>/Vitis_HLS/<version>/settings64.sh"; \
	  echo "             (2023.2 and later: <install>/Vitis/<version>/settings64.sh; from 2024.2"; \
	  echo "             the unified vitis-run --mode hls is used when vitis_hls is gone)"; \
	  echo "  vivado, bootgen: AMD Vivado 2022.2 or later (bootgen ships with it);"; \
	  echo "             source <install>/Vivado/<version>/settings64.sh"; \
	  echo "  Then run this again. The C simulation needs none of them: make hls-csim, make test."; \
	  exit 1; fi
endef

need-vitis:
	$(call need_tools,vitis_hls/vitis-run,ip)
need-bitstream-tools:
	$(call need_tools,vitis_hls/vitis-run vivado bootgen,bitstream)

# --- Vitis HLS ------------------------------------------------------------------
# vitis_hls (2022.2 ..), else the unified CLI's vitis-run (2024.2 ..), which runs
# the same Tcl.
VITIS_HLS := $(if $(shell command -v vitis_hls 2>/dev/null),vitis_hls -f,vitis-run --mode hls --tcl)

# Vitis's csim builds the testbench, which needs libapriltag's headers.
APRILTAG_INC ?= /usr/include/apriltag
need-tb:
	@if { [ "$(CSIM)" = 1 ] || [ "$(TB)" = 1 ]; } && [ ! -f "$(APRILTAG_INC)/apriltag.h" ]; then \
	  echo "make -C hls: csim and cosim build the testbench, which needs libapriltag's headers in"; \
	  echo "  $(APRILTAG_INC) (Debian: apt-get install libapriltag-dev; elsewhere APRILTAG_INC=...),"; \
	  echo "  or run ip with CSIM=0 (the same C simulation runs in make test)."; \
	  exit 1; fi

ip: need-vitis need-tb $(IP_STAMP)

$(IP_STAMP): $(HLS_SRC) ../tests/hls/zt_core_tb.cpp
	ZT_APRILTAG_INC=$(APRILTAG_INC) ZT_BOARD=$(BOARD) ZT_CLOCK_MHZ=$(CLOCK_MHZ) ZT_OUT=$(OUT_ABS) CSIM=$(CSIM) CSYNTH=1 \
	  COSIM=0 EXPORT=1 $(VITIS_HLS) run_hls.tcl
	@test -f $@ || { echo "make -C hls ip: Vitis HLS finished without exporting $@"; exit 1; }

cosim: TB = 1
cosim: need-vitis need-tb
	ZT_APRILTAG_INC=$(APRILTAG_INC) ZT_BOARD=$(BOARD) ZT_CLOCK_MHZ=$(CLOCK_MHZ) ZT_OUT=$(OUT_ABS) CSIM=$(CSIM) CSYNTH=1 \
	  COSIM=1 EXPORT=1 $(VITIS_HLS) run_hls.tcl

# --- Vivado + bootgen -------------------------------------------------------------
# All three tools are checked before the (long) HLS run starts.
bitstream: need-bitstream-tools need-tb $(BITBIN)

$(BIT): $(IP_STAMP) vivado/zt_bd.tcl vivado/build_bitstream.tcl
	ZT_BOARD=$(BOARD) ZT_CLOCK_MHZ=$(CLOCK_MHZ) ZT_IP_DIR=$(IP_DIR) ZT_OUT=$(OUT_ABS) \
	  ZT_JOBS=$(JOBS) ZT_PS7_PRESET=$(PS7_PRESET) ZT_DDR_MB=$(DDR_MB) \
	  vivado -mode batch -nojournal -log $(OUT_ABS)/vivado-$(NAME).log \
	  -source vivado/build_bitstream.tcl

$(BITBIN): $(BIT) scripts/make_bitbin.sh
	scripts/make_bitbin.sh $< $@

# --- without the tools ------------------------------------------------------------
csim:
	$(MAKE) -C .. hls-csim

clean:
	rm -rf $(OUT_ABS)
