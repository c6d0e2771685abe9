#!/usr/bin/env bash
# `make dtbs-check`: validates what `make dtbs` built, after mk/devicetree.mk
# has run dt-doc-validate on the binding and compiled the test trees.
#
#   devicetree/scripts/dtbs-check.sh OUT LINUX
#     OUT    build/devicetree (overlays, vm/, tests/, example/, processed-schema.json)
#     LINUX  build/devicetree/linux (mainline zynq-7000.dtsi and dt-bindings headers)
#
# Prints one line per check and a summary; exits non-zero if any check fails.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${1:?usage: dtbs-check.sh OUT LINUX}
linux=${2:?usage: dtbs-check.sh OUT LINUX}
schema=$out/processed-schema.json
check=$here/dt-check.sh
node=/fpga-full/zynqtag@43c00000 # the overlays put the core under the FPGA region
pass=0 fail=0
ok() { echo "dtbs-check: ok   $*"; pass=$((pass + 1)); }
bad() { echo "dtbs-check: FAIL $*" >&2; fail=$((fail + 1)); }
run() { if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); fi; }

# 1. Our copies of the dt-bindings constants equal the kernel's.
for c in "GIC_SPI interrupt-controller/arm-gic.h" "IRQ_TYPE_LEVEL_HIGH interrupt-controller/irq.h" \
	"GPIO_ACTIVE_LOW gpio/gpio.h"; do
	set -- $c
	ours=$(awk -v n=$1 '$1 ~ /define$/ && $2 == n { print $3 }' "$root/devicetree/include/zynqtag-dt.h")
	theirs=$(awk -v n=$1 '$1 ~ /define$/ && $2 == n { print $3 }' "$linux/include/dt-bindings/$2")
	if [ -n "$ours" ] && [ "$ours" = "$theirs" ]; then ok "$1 = $ours as in dt-bindings/$2"
	else bad "$1: zynqtag-dt.h has '$ours', dt-bindings/$2 has '$theirs'"; fi
done

# 2. The binding's ranges are the shared headers' limits.
if msg=$(python3 - "$root" <<'PY'
import re, sys, yaml
root = sys.argv[1]
def defs(path):
    return {m.group(1): m.group(2) for m in
            re.finditer(r'^#define\s+(ZT_\w+)\s+(\w+)', open(path).read(), re.M)}
px = defs(root + '/include/zynqtag/pixel.h')
rg = defs(root + '/include/zynqtag/regs.h')
b = yaml.safe_load(open(root + '/devicetree/bindings/media/zynqtag,fpga-core.yaml'))['properties']
want = {
    ('zynqtag,max-width', 'minimum'): int(px['ZT_MIN_WIDTH']),
    ('zynqtag,max-width', 'maximum'): int(px['ZT_MAX_WIDTH']),
    ('zynqtag,max-width', 'default'): int(px['ZT_MAX_WIDTH']),
    ('zynqtag,max-height', 'minimum'): int(px['ZT_MIN_HEIGHT']),
    ('zynqtag,max-height', 'maximum'): int(px['ZT_MAX_HEIGHT']),
    ('zynqtag,max-height', 'default'): int(px['ZT_MAX_HEIGHT']),
    ('zynqtag,axi-data-width', 'enum'): [8 * int(rg['ZT_HW_BEAT_BYTES'])],
    ('zynqtag,axi-data-width', 'default'): 8 * int(rg['ZT_HW_BEAT_BYTES']),
}
errs = [f'{p} {k}: binding {b[p].get(k)!r}, headers {v!r}' for (p, k), v in want.items() if b[p].get(k) != v]
print('; '.join(errs) if errs else f'{len(want)} limits agree')
sys.exit(1 if errs else 0)
PY
); then ok "binding vs pixel.h/regs.h: $msg"; else bad "binding vs pixel.h/regs.h: $msg"; fi

# 2b. dt-doc-validate has teeth: broken copies of the binding must be refused.
bad_binding() { # expected-message, python statement on b (the binding as a dict)
	local want=$1 edit=$2 dir=$out/bad-binding msg
	rm -rf "$dir" && mkdir -p "$dir/media"
	python3 - "$root/devicetree/bindings/media/zynqtag,fpga-core.yaml" "$dir/media/zynqtag,fpga-core.yaml" "$edit" <<'PY'
import sys, yaml
b = yaml.safe_load(open(sys.argv[1]))
exec(sys.argv[3])
yaml.safe_dump(b, open(sys.argv[2], 'w'), sort_keys=False)
PY
	msg=$(dt-doc-validate -u "$dir" "$dir/media/zynqtag,fpga-core.yaml" 2>&1)
	if grep -qF -- "$want" <<<"$msg"; then ok "dt-doc-validate refuses a binding with: $edit"
	else bad "dt-doc-validate did not refuse ($edit) with '$want': $msg"; fi
	rm -rf "$dir"
}
bad_binding "Vendor specific properties must have a type and description" \
	"del b['properties']['zynqtag,max-width']['description']"
bad_binding "relative path/filename doesn't match" \
	"b['\$id'] = 'http://devicetree.org/schemas/zynqtag.yaml#'"

# 3. The binding's own example.
run "$check" -s "$schema" -n /example-0/zynqtag@43c00000 "$out/example/zynqtag,fpga-core.dtb"

# 4. Each overlay, applied to the Zynq-7000 base: dt-validate skips what is
#    under __overlay__, so the merged tree is what gets validated.
base=$out/tests/zynq-base.dtb
for dtbo in "$out"/*.dtbo; do
	name=$(basename "$dtbo" .dtbo)
	merged=$out/tests/$name-merged.dtb
	if ! fdtoverlay -i "$base" -o "$merged" "$dtbo"; then
		bad "$dtbo does not apply to $base (fdtoverlay)"; continue
	fi
	fw=$(fdtget "$merged" /fpga-full firmware-name 2>/dev/null)
	if [ "$fw" = "$name.bit.bin" ]; then ok "$name: /fpga-full firmware-name = $fw"
	else bad "$name: /fpga-full firmware-name is '$fw', want $name.bit.bin"; fi
	clkc=$(fdtget -t x "$merged" /axi/slcr@f8000000/clkc@100 phandle)
	intc=$(fdtget -t x "$merged" /axi/interrupt-controller@f8f01000 phandle)
	if [ "$(fdtget -t x "$merged" $node clocks)" = "$clkc f" ] &&
		[ "$(fdtget -t x "$merged" $node interrupt-parent)" = "$intc" ] &&
		[ "$(fdtget -t x "$merged" $node interrupts)" = "0 1d 4" ] &&
		[ "$(fdtget -t x "$merged" $node reg)" = "43c00000 10000" ]; then
		ok "$name: reg 0x43c00000+0x10000, GIC SPI 29 level high on intc, clocks <&clkc 15>"
	else
		bad "$name: core node resolves wrongly: reg '$(fdtget -t x "$merged" $node reg)'" \
			"interrupts '$(fdtget -t x "$merged" $node interrupts)' clocks '$(fdtget -t x "$merged" $node clocks)' (clkc $clkc, intc $intc)"
	fi
	run "$check" -s "$schema" -b "$base" -n $node "$merged"
done

# 5. Test trees: ok-* must validate, bad-* must be rejected with their message.
for t in "$out"/tests/ok-*.dtb; do
	run "$check" -s "$schema" -b "$base" -n $node "$t"
done
for t in "$out"/tests/bad-*.dtb; do
	src=$root/devicetree/tests/$(basename "$t" .dtb).dts
	expect=$(sed -n 's|^// dt-check-expect: ||p' "$src")
	if [ -z "$expect" ]; then bad "$src has no '// dt-check-expect:' line"; continue; fi
	run "$check" -s "$schema" -b "$base" -n $node -x "$expect" "$t"
done

# 6. The QEMU virt bench tree, and the generator's refusals.
vm=$out/vm
run "$check" -s "$schema" -b "$vm/virt-base.dtb" -n /zynqtag@b000000 "$vm/virt-zynqtag.dtb"
gen=$root/devicetree/vm/make-vm-dtb.sh
refuse() { # expected-message, args...
	local want=$1; shift
	local msg
	if msg=$("$gen" "$@" "$vm/refused.dtb" 2>&1); then
		bad "make-vm-dtb.sh $* succeeded, expected: $want"
	elif grep -qF -- "$want" <<<"$msg"; then
		ok "make-vm-dtb.sh $* refused: ${msg#make-vm-dtb.sh: }"
	else
		bad "make-vm-dtb.sh $* failed without '$want': $msg"
	fi
}
printf 'not a tree\n' >"$vm/junk.dtb"
refuse "not a flattened device tree" "$vm/junk.dtb"
refuse "is not a QEMU virt machine's tree" "$base"
refuse "already has a zynqtag node" "$vm/virt-zynqtag.dtb"
refuse "GIC SPI 16 is not free: a device of" --spi 16 "$vm/virt-base.dtb"
refuse "GIC SPI 60 is not free: QEMU virt's GICv2m" --spi 60 "$vm/virt-base.dtb"
refuse "overlaps /pl011@9000000 reg" --addr 0x09000000 "$vm/virt-base.dtb"
refuse "overlaps /platform-bus@c000000 ranges" --addr 0x0c010000 "$vm/virt-base.dtb"
rm -f "$vm/junk.dtb" "$vm/refused.dtb"

echo "dtbs-check: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
