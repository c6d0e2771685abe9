#!/usr/bin/env bash
# Adds the zynqtag model's node to a QEMU virt machine's device tree, for the
# VM bench (tests/vm/).
#
#   devicetree/vm/make-vm-dtb.sh [--spi N] [--addr HEX] [--compatible STR]
#                                [--reset-gpio LINE] [--clock-hz HZ] BASE.dtb OUT.dtb
#
# BASE.dtb: the tree QEMU dumps, e.g.
#   qemu-system-arm -M virt,dumpdtb=BASE.dtb -cpu cortex-a15 -m 512
# OUT.dtb: BASE plus /zynqtag@<addr>, compatible "zynqtag,model" (or STR:
# "zynqtag,fpga-core-1.0" for the bench's model-backed core node), written
# from the same node source as the board overlays (include/zynqtag-core.dtsi);
# boot with qemu-system-arm ... -dtb OUT.dtb (same -M/-cpu/-m/-smp as the dump).
# BASE may already hold zynqtag nodes at other addresses (run the script
# once per node).
#   --reset-gpio LINE  reset-gpios = line LINE (0..2) of virt's PL061, active
#                      low (line 3 is the power key)
#   --clock-hz HZ      ap_clk from a fixed-clock node of HZ added to the tree,
#                      with assigned-clocks/assigned-clock-rates = HZ (what
#                      the board overlays set for FCLK0); default: virt's
#                      apb-pclk and no assigned rate
#
# The virt tree has no labels, so the GIC is the root's interrupt-parent and
# the clock is the root's fixed-clock (apb-pclk); their phandles are read
# with fdtget and patched in. The model has no registers: its reg is a hole
# in virt's memory map that no device decodes (default 0x0b000000, 64 KiB,
# between virtio-mmio and the platform bus), so the driver must not touch it.
# Its interrupt (default GIC SPI 200, level high) must be free: the script
# refuses an SPI that a node of BASE uses (interrupts, interrupt-map) or that
# QEMU hands out at run time without a node (GICv2m MSIs 48..111, dynamic
# platform-bus devices 112..175), and a reg range that overlaps a node's reg
# or ranges.
set -euo pipefail
prog=make-vm-dtb.sh
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
die() { echo "$prog: $*" >&2; exit 1; }
usage() { echo "usage: $prog [--spi N] [--addr HEX] [--compatible STR] [--reset-gpio LINE] [--clock-hz HZ] BASE.dtb OUT.dtb" >&2; exit 2; }

spi=200
addr=0x0b000000
size=0x10000
compat=zynqtag,model
rgpio=
clk_hz=
while [ $# -gt 0 ]; do
	case $1 in
	--spi) [ $# -ge 2 ] || usage; spi=$2; shift 2 ;;
	--addr) [ $# -ge 2 ] || usage; addr=$2; shift 2 ;;
	--compatible) [ $# -ge 2 ] || usage; compat=$2; shift 2 ;;
	--reset-gpio) [ $# -ge 2 ] || usage; rgpio=$2; shift 2 ;;
	--clock-hz) [ $# -ge 2 ] || usage; clk_hz=$2; shift 2 ;;
	-h | --help) usage ;;
	--) shift; break ;;
	-*) echo "$prog: unknown option $1" >&2; usage ;;
	*) break ;;
	esac
done
[ $# -eq 2 ] || usage
base=$1 out=$2

for t in dtc fdtget cpp; do
	command -v $t >/dev/null || die "$t not found (Debian packages device-tree-compiler, cpp; run scripts/setup.sh)"
done
[[ $spi =~ ^[0-9]+$ ]] || die "--spi wants a decimal SPI number, got '$spi'"
[[ $addr =~ ^0x[0-9a-fA-F]+$ ]] || die "--addr wants a hex address (0x...), got '$addr'"
(( addr % 0x10000 == 0 )) || die "--addr $addr is not 64 KiB aligned"
case $compat in zynqtag,model | zynqtag,fpga-core-1.0) ;; *) die "--compatible wants zynqtag,model or zynqtag,fpga-core-1.0, got '$compat'" ;; esac
[ -z "$rgpio" ] || [[ $rgpio =~ ^[0-2]$ ]] || die "--reset-gpio wants a PL061 line 0..2, got '$rgpio'"
[ -z "$clk_hz" ] || [[ $clk_hz =~ ^[1-9][0-9]*$ ]] || die "--clock-hz wants a rate in Hz, got '$clk_hz'"
[ -f "$base" ] || die "no such file: $base"
fdtget "$base" / compatible >/dev/null 2>&1 ||
	die "$base is not a flattened device tree (dump one with qemu-system-arm -M virt,dumpdtb=FILE)"
fdtget "$base" / compatible | grep -qw 'linux,dummy-virt' ||
	die "$base is not a QEMU virt machine's tree (root compatible: $(fdtget "$base" / compatible))"
if fdtget -l "$base" / | grep -qx "zynqtag@$(printf '%x' "$addr")"; then
	die "$base already has a zynqtag node at $addr"
fi

# pixel.h's frame limits: the same values the board overlays get.
pixel_h=$root/include/zynqtag/pixel.h
max_w=$(awk '$1 == "#define" && $2 == "ZT_MAX_WIDTH" { print $3 }' "$pixel_h")
max_h=$(awk '$1 == "#define" && $2 == "ZT_MAX_HEIGHT" { print $3 }' "$pixel_h")
[[ $max_w =~ ^[0-9]+$ && $max_h =~ ^[0-9]+$ ]] || die "cannot read ZT_MAX_WIDTH/HEIGHT from $pixel_h"

hex() { printf '0x%x' "$1"; }
get() { fdtget -t x "$base" "$@" 2>/dev/null; } # cells as hex words, empty if absent

acells=$(( 0x$(get / '#address-cells' || echo 2) ))
scells=$(( 0x$(get / '#size-cells' || echo 1) ))
children=$(fdtget -l "$base" /)

# The GIC: the root's interrupt-parent, an interrupt controller with 3 cells.
gic_ph=$(get / interrupt-parent) || die "$base: the root has no interrupt-parent"
gic=
for n in $children; do
	if [ "$(get "/$n" phandle)" = "$gic_ph" ]; then gic=/$n; break; fi
done
[ -n "$gic" ] || die "$base: no node has the root's interrupt-parent phandle 0x$gic_ph"
fdtget "$base" "$gic" compatible | grep -q 'gic' || die "$base: $gic is not a GIC ($(fdtget "$base" "$gic" compatible))"
[ "$(( 0x$(get "$gic" '#interrupt-cells') ))" -eq 3 ] || die "$base: $gic does not take 3 interrupt cells"

# The clock: a root fixed-clock with #clock-cells = 0 and a phandle (apb-pclk).
clk= clk_ph=
for n in $children; do
	fdtget "$base" "/$n" compatible 2>/dev/null | grep -qx 'fixed-clock' || continue
	[ "$(( 0x$(get "/$n" '#clock-cells' || echo 1) ))" -eq 0 ] || continue
	ph=$(get "/$n" phandle) || continue
	clk=/$n clk_ph=$ph
	[ "$n" = apb-pclk ] && break
done
[ -n "$clk" ] || die "$base: no fixed-clock with a phandle under / to give the model"

# The reset line: virt's PL061 (gpio-keys uses its line 3).
gpio_ph=
if [ -n "$rgpio" ]; then
	for n in $children; do
		fdtget "$base" "/$n" compatible 2>/dev/null | grep -qw 'arm,pl061' || continue
		gpio_ph=$(get "/$n" phandle) || continue
		break
	done
	[ -n "$gpio_ph" ] || die "$base: no PL061 with a phandle for --reset-gpio"
fi

# SPIs in use. Every interrupts property of the tree (virt's devices all sit
# on the GIC; type 0 = SPI) and the GIC specifiers of interrupt-maps.
dts=$(dtc -q -I dtb -O dts "$base") || die "dtc cannot decompile $base"
gic_acells=$(( 0x$(get "$gic" '#address-cells' || echo 0) ))
used=$(awk -v gic=$((0x$gic_ph)) -v gac=$gic_acells '
	function num(t,   v, k) { # "0x1d" or "29" -> 29 (mawk has no strtonum)
		if (t !~ /^0x/) return t + 0
		v = 0
		for (k = 3; k <= length(t); k++) v = v * 16 + index("0123456789abcdef", tolower(substr(t, k, 1))) - 1
		return v
	}
	function cells(s,   a, n, i) { # "<0x1 0x2>, <3>" -> c[1..n]
		gsub(/[<>,;]/, " ", s); n = split(s, a, " ")
		for (i = 1; i <= n; i++) c[i] = num(a[i])
		return n
	}
	$1 == "interrupts" && $2 == "=" {
		n = cells(substr($0, index($0, "=") + 1))
		if (n % 3 == 0) for (i = 1; i <= n; i += 3) if (c[i] == 0) print c[i + 1]
	}
	$1 == "interrupt-map" && $2 == "=" {
		n = cells(substr($0, index($0, "=") + 1))
		for (i = 1; i <= n; i++)
			if (c[i] == gic && i + gac + 3 <= n && c[i + gac + 1] == 0) print c[i + gac + 2]
	}' <<<"$dts" | sort -n -u)
spi_owner() {
	if grep -qx "$1" <<<"$used"; then echo "a device of $base"; return; fi
	if (( $1 >= 48 && $1 <= 111 )); then echo "QEMU virt's GICv2m MSI frame (SPIs 48..111)"; return; fi
	if (( $1 >= 112 && $1 <= 175 )); then echo "QEMU virt's dynamic platform-bus devices (SPIs 112..175)"; return; fi
	if (( $1 > 255 )); then echo "nobody: QEMU virt's GIC has SPIs 0..255 only"; return; fi
}
owner=$(spi_owner "$spi")
[ -z "$owner" ] || die "GIC SPI $spi is not free: $owner"

# Address ranges in use: reg of every root node and the parent side of every
# root node's ranges (the platform bus, PCIe windows), plus one level below.
overlaps() { # node: does any reg/ranges of node overlap [addr, addr+size)?
	local node=$1 words ca cs pa i a s per
	for prop in reg ranges; do
		words=($(get "$node" $prop)) || continue
		[ ${#words[@]} -gt 0 ] || continue
		if [ $prop = reg ]; then
			parent=${node%/*}; parent=${parent:-/}
			ca=0; pa=$(( 0x$(get "$parent" '#address-cells' || echo 2) )); cs=$(( 0x$(get "$parent" '#size-cells' || echo 1) ))
		else
			ca=$(( 0x$(get "$node" '#address-cells' || echo 2) )); pa=$acells; cs=$(( 0x$(get "$node" '#size-cells' || echo 1) ))
		fi
		[ "$node" != / ] || continue
		per=$(( ca + pa + cs ))
		for (( i = 0; i + per <= ${#words[@]}; i += per )); do
			a=0; for (( j = ca; j < ca + pa; j++ )); do a=$(( (a << 32) | 0x${words[i + j]} )); done
			s=0; for (( j = ca + pa; j < per; j++ )); do s=$(( (s << 32) | 0x${words[i + j]} )); done
			[ $prop = reg ] || [ "${node%/*}" = "" ] || continue # only root-level ranges are in CPU addresses
			if (( addr < a + s && a < addr + size )); then
				echo "$node $prop $(hex $a)+$(hex $s)"; return
			fi
		done
	done
}
for n in $children; do
	hit=$(overlaps "/$n")
	[ -z "$hit" ] || die "reg $(hex $addr)+$(hex $size) overlaps $hit"
done

# Write the node from the shared source, with the virt machine's phandles.
cells() { # value, ncells -> "0x0 0x0b000000"
	local v=$1 n=$2 s= k
	for (( k = n - 1; k >= 0; k-- )); do s+=" $(hex $(( (v >> (32 * k)) & 0xffffffff )))"; done
	echo "${s# }"
}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
unit=$(printf '%x' $addr)
extra=()
clocks="0x$clk_ph"
{
	echo '/ {'
	if [ -n "$clk_hz" ]; then
		# FCLK0's stand-in: a fixed clock at the rate the bitstream is built for
		printf '\tzt_fclk_%s: zynqtag-fclk-%s {\n\t\tcompatible = "fixed-clock";\n' "$unit" "$unit"
		printf '\t\t#clock-cells = <0>;\n\t\tclock-frequency = <%s>;\n\t};\n' "$clk_hz"
		clocks="&zt_fclk_$unit"
		extra+=(-DZT_CLOCK_RATE="$clk_hz")
	fi
	echo '#include "zynqtag-core.dtsi"'
	echo '};'
} >"$tmp/node.dtsi"
[ -z "$rgpio" ] || extra+=(-DZT_RESET_GPIOS="0x$gpio_ph $rgpio GPIO_ACTIVE_LOW")
cpp -nostdinc -undef -D__DTS__ -x assembler-with-cpp -P -I "$root/devicetree/include" \
	-DZT_MAX_WIDTH="$max_w" -DZT_MAX_HEIGHT="$max_h" \
	-DZT_COMPATIBLE="\"$compat\"" \
	-DZT_UNIT="$unit" \
	-DZT_REG="$(cells $addr $acells) $(cells $size $scells)" \
	-DZT_INTERRUPT_PARENT="0x$gic_ph" \
	-DZT_INTERRUPTS="GIC_SPI $spi IRQ_TYPE_LEVEL_HIGH" \
	-DZT_CLOCKS="$clocks" "${extra[@]}" \
	"$tmp/node.dtsi" >"$tmp/node.dts" || die "cpp failed on the node source"
{ echo "$dts"; cat "$tmp/node.dts"; } >"$tmp/out.dts"
dtc -q -I dts -O dtb -o "$tmp/out.dtb" "$tmp/out.dts" || die "dtc failed to build the tree"
node=/zynqtag@$unit
[ "$(fdtget "$tmp/out.dtb" $node compatible)" = "$compat" ] || die "the node did not land in $out"
mv "$tmp/out.dtb" "$out"
echo "$prog: $out: $node compatible $compat reg $(hex $addr)+$(hex $size)" \
	"interrupts <GIC_SPI $spi LEVEL_HIGH> on $gic (phandle 0x$gic_ph)," \
	"clock $([ -n "$clk_hz" ] && echo "fixed $clk_hz Hz" || echo "$clk (phandle 0x$clk_ph)")${rgpio:+, reset-gpios PL061 line $rgpio}"
