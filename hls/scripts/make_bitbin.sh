#!/bin/sh
# Converts a Vivado .bit into the .bit.bin the Linux FPGA manager loads
# (byte-swapped raw bitstream, no header), with Xilinx's bootgen.
#   make_bitbin.sh IN.bit OUT.bit.bin
set -eu
if [ $# -ne 2 ]; then
	echo "usage: $0 IN.bit OUT.bit.bin" >&2
	exit 2
fi
in=$1
out=$2
if ! command -v bootgen >/dev/null 2>&1; then
	echo "make_bitbin.sh: bootgen is not on PATH (it comes with Vivado/Vitis: source <install>/Vivado/<version>/settings64.sh)" >&2
	exit 1
fi
[ -f "$in" ] || { echo "make_bitbin.sh: $in: no such bitstream" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$in" "$work/zynqtag.bit"
printf 'all:\n{\n\t%s\n}\n' "$work/zynqtag.bit" > "$work/zynqtag.bif"
# -process_bitstream bin writes <input>.bit.bin beside the input .bit.
(cd "$work" && bootgen -image zynqtag.bif -arch zynq -process_bitstream bin -w on)
[ -s "$work/zynqtag.bit.bin" ] || { echo "make_bitbin.sh: bootgen produced no zynqtag.bit.bin" >&2; exit 1; }
cp "$work/zynqtag.bit.bin" "$out"
echo "FPGA manager image: $out (copy to /lib/firmware/ on the board)"
