#!/usr/bin/env bash
# The VM bench: for each kernel series given (6.1, 6.12), boots Debian's
# armhf kernel in qemu-system-arm -M virt with the zynqtag model's node
# (devicetree/vm/make-vm-dtb.sh) and a busybox initramfs, runs
# tests/vm/guest/guest.sh inside (v4l2-compliance, a v4l2-ctl pipeline,
# stress, faults, hooks from tests/vm/guest.d/), gets the results back from
# a second virtio disk, compares the pipeline's planes with the CPU
# backend (build/bin/zynqtag-planes) byte for byte, and prints one summary
# line per kernel. Exit status non-zero on any failure.
#
#   tests/vm/run.sh 6.1 6.12        (make vm-test; KERNELS=6.1 for one)
#   tests/vm/run.sh debug           (make vm-test KERNELS=debug: the debug
#                                    kernel of debug-kernel.sh, KASAN, lockdep,
#                                    DMA-API debug; slower, not in make test)
# Needs: make kernel (zynqtag.ko and v4l2loopback.ko per kernel), build/bin/zynqtag-planes,
# optionally build-armhf/ (binaries for the hooks).
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
vm=$top/build/vm
QEMU_TIMEOUT=${ZT_VM_TIMEOUT:-1200}
# the debug kernel runs the same bench several times slower
QEMU_TIMEOUT_DEBUG=${ZT_VM_TIMEOUT_DEBUG:-4800}
QEMU_SMP=${ZT_VM_SMP:-2}
planes_tool=$top/build/bin/zynqtag-planes
W=320 H=240
# what counts as a kernel report (shared with the guest's dmesg check)
. "$here/guest/reports.sh"

die() { echo "vm-test: $*" >&2; exit 1; }
[ $# -gt 0 ] || die "usage: run.sh 6.1|6.12..."
for t in qemu-system-arm dtc depmod cpio gzip arm-linux-gnueabihf-gcc xz; do
	command -v $t >/dev/null || die "$t not found (run make setup)"
done
[ -x "$planes_tool" ] || die "$planes_tool missing (make build)"
# make vm-test has fetched already (make kernel); alone, fetch what is missing
for k in "$@"; do
	[ -s "$vm/$k/env.sh" ] || "$here/fetch.sh" "$k" >/dev/null || die "fetch failed"
done

# The guest's stress program, static armhf, with the shared headers.
stress=$vm/zt-stress
if [ ! -x "$stress" ] || [ "$here/zt-stress.c" -nt "$stress" ] ||
	[ "$top/include/zynqtag/pixel.h" -nt "$stress" ]; then
	arm-linux-gnueabihf-gcc -static -O2 -Wall -Wextra -Werror -I"$top/include" \
		-I"$top/kernel/uapi" -o "$stress" "$here/zt-stress.c" || die "cannot build zt-stress"
fi

# The test frame: deterministic, edges and texture, 8-bit grey.
frame=$vm/frame-${W}x${H}.raw
python3 - "$frame" $W $H <<'PY'
import sys
path, w, h = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
r = 12345
out = bytearray()
for y in range(h):
    for x in range(w):
        r = (r * 1103515245 + 12345) & 0x7fffffff
        v = (x * 255 // w + y * 128 // h) // 2
        if ((x // 20) + (y // 20)) % 2:
            v += 90
        if (x - w // 2) ** 2 + (y - h // 2) ** 2 < (h // 4) ** 2:
            v = 255 - v
        v += (r >> 16) % 24
        out.append(max(0, min(255, v)))
open(path, "wb").write(out)
PY

# module closure: names -> their files and dependencies (from modules.dep)
mod_closure() { # root kver names...
	local root=$1 kver=$2
	shift 2
	local dep=$root/lib/modules/$kver/modules.dep
	python3 - "$dep" "$@" <<'PY'
import sys, re
dep = {}
for line in open(sys.argv[1]):
    k, _, v = line.partition(":")
    dep[k.strip()] = v.split()
byname = {re.sub(r"\.ko(\.xz|\.zst|\.gz)?$", "", k.rsplit("/", 1)[-1]).replace("-", "_"): k for k in dep}
seen, todo = set(), [byname[n.replace("-", "_")] for n in sys.argv[2:]]
while todo:
    m = todo.pop()
    if m in seen:
        continue
    seen.add(m)
    todo += dep[m]
print("\n".join(sorted(seen)))
PY
}

# The shared libraries the hook binaries need beyond the guest's own, from
# the host's armhf multiarch folders (packages installed by scripts/setup.sh).
# A library found nowhere is check-closure.py's to report, and to fail on.
copy_needed() { # initramfs
	local ir=$1 f lib found d changed=1
	local have=("$ir/lib/arm-linux-gnueabihf" "$ir/usr/lib/arm-linux-gnueabihf" "$ir/opt/zt/lib")
	local host=(/usr/lib/arm-linux-gnueabihf /lib/arm-linux-gnueabihf /usr/arm-linux-gnueabihf/lib)
	while [ $changed = 1 ]; do
		changed=0
		for f in "$ir"/opt/zt/bin/* "$ir"/opt/zt/lib/*; do
			[ -f "$f" ] || continue
			for lib in $(readelf -d "$f" 2>/dev/null | sed -n 's/.*Shared library: \[\(.*\)\]/\1/p'); do
				found=
				for d in "${have[@]}"; do [ -e "$d/$lib" ] && found=1 && break; done
				[ -z "$found" ] || continue
				for d in "${host[@]}"; do
					if [ -e "$d/$lib" ]; then
						cp -L "$d/$lib" "$ir/opt/zt/lib/$lib"
						changed=1 found=1
						break
					fi
				done
			done
		done
	done
}

build_initramfs() { # series -> $d/initrd.gz
	local k=$1
	local d=$vm/$1
	. "$d/env.sh"
	local root=$d/root
	local mods=$root/lib/modules/$ZT_KVER
	[ -s "$mods/modules.dep" ] && [ "$mods/modules.dep" -nt "$d/stamp" ] || depmod -b "$root" "$ZT_KVER"
	local ir=$d/initramfs
	rm -rf "$ir"
	mkdir -p "$ir"/{bin,sbin,lib,usr/bin,zt/bin,zt/data,zt/guest.d,opt/zt/bin,opt/zt/lib,lib/modules/zt}
	local u=$vm/userland/root
	# Debian 13's packages are merged-/usr: /usr/bin/busybox, the loader at
	# /usr/lib/ld-linux-armhf.so.3 (reached through /lib, its ELF interpreter path)
	cp "$u/usr/bin/busybox" "$ir/bin/busybox" || return 1
	ln -s busybox "$ir/bin/sh"
	mkdir -p "$ir/usr/lib"
	cp -a "$u/usr/lib/." "$ir/usr/lib/" || return 1
	cp -a "$ir/usr/lib/ld-linux-armhf.so.3" "$ir/lib/" || return 1
	ln -s ../usr/lib/arm-linux-gnueabihf "$ir/lib/arm-linux-gnueabihf"
	cp "$u/usr/bin/v4l2-ctl" "$u/usr/bin/v4l2-compliance" "$ir/usr/bin/" || return 1
	# GStreamer (the guest's v4l2convert pipeline): gst-launch-1.0, the three
	# plugins it uses (GST_PLUGIN_SYSTEM_PATH=/usr/lib/gstreamer-1.0 in the
	# guest) and the pinned packages' libraries
	local g=$vm/gst/root gl=$vm/gst/root/usr/lib/arm-linux-gnueabihf pl
	if [ -x "$g/usr/bin/gst-launch-1.0" ]; then
		cp "$g/usr/bin/gst-launch-1.0" "$ir/usr/bin/"
		mkdir -p "$ir/usr/lib/gstreamer-1.0"
		for pl in coreelements videotestsrc video4linux2; do
			cp "$gl/gstreamer-1.0/libgst$pl.so" "$ir/usr/lib/gstreamer-1.0/"
		done
		find "$gl" -maxdepth 1 -name 'lib*.so*' -exec cp -a {} "$ir/usr/lib/arm-linux-gnueabihf/" \;
	fi
	# kernel modules: the closure of what the tests load, decompressed
	local m
	while read -r m; do
		[ -n "$m" ] || continue
		mkdir -p "$ir/lib/modules/$ZT_KVER/$(dirname "$m")"
		case $m in
		*.xz) xz -dc "$mods/$m" >"$ir/lib/modules/$ZT_KVER/${m%.xz}" ;;
		*) cp "$mods/$m" "$ir/lib/modules/$ZT_KVER/$m" ;;
		esac
	done < <(mod_closure "$root" "$ZT_KVER" videobuf2-dma-contig v4l2-mem2mem vivid vgem virtio_mmio virtio_blk)
	cp "$mods/modules.order" "$mods/modules.builtin" "$mods/modules.builtin.modinfo" "$ir/lib/modules/$ZT_KVER/" 2>/dev/null
	depmod -b "$ir" "$ZT_KVER"
	cp "$top/build/kernel/$k/zynqtag.ko" "$ir/lib/modules/zt/"
	# the MJPEG hook's camera (make kernel builds it beside zynqtag.ko)
	cp "$top/build/kernel/$k/v4l2loopback/v4l2loopback.ko" "$ir/lib/modules/zt/" || return 1
	cp "$stress" "$ir/zt/bin/"
	cp "$frame" "$ir/zt/data/frame.raw"
	cp "$here/guest/init" "$ir/init"
	cp "$here/guest/guest.sh" "$ir/zt/guest.sh"
	cp "$here/guest/reports.sh" "$ir/zt/reports.sh"
	cp "$here"/guest.d/*.sh "$ir/zt/guest.d/" 2>/dev/null || true
	# what the hooks' host sides prepared (guest.d/NAME.host prepare): /zt/data/NAME
	for h in "$here"/guest.d/*.host; do
		[ -x "$h" ] || continue
		mkdir -p "$ir/zt/data/$(basename "$h" .host)"
		cp -a "$vm/hostdata/$(basename "$h" .host)/." "$ir/zt/data/$(basename "$h" .host)/"
	done
	# the armhf build of lib/ and tools/ for the hooks: the programs that need
	# only the library (those that read pictures through OpenCV stay out: the
	# guest has no OpenCV, and its closure would not fit the initramfs)
	local arm=$top/build-armhf
	# the programs and the test programs (tests/bin), as one folder in the guest
	if [ -d "$arm/bin" ]; then
		for f in "$arm"/bin/* "$arm"/tests/bin/*; do
			[ -f "$f" ] || continue
			readelf -d "$f" 2>/dev/null | grep -q 'Shared library: \[libopencv_' || cp -a "$f" "$ir/opt/zt/bin/"
		done
		find "$arm" -name 'lib*.so*' \( -type f -o -type l \) -exec cp -a {} "$ir/opt/zt/lib/" \;
		copy_needed "$ir"
	fi
	python3 "$here/check-closure.py" "$ir" || return 1
	(cd "$ir" && find . | cpio -o -H newc --quiet | gzip -1) >"$d/initrd.gz"
}

# The exact packages this run uses (tests/vm/pins.txt, the one record of them).
echo "vm-test: packages (tests/vm/pins.txt):"
for k in "$@"; do
	awk -v g="kernel-$k" '$1 == g { printf "  %-44s %s\n", $4, $5 }' "$here/pins.txt"
done
awk '$1 == "guest" && $4 ~ /^(v4l-utils|libc6|busybox-static):/ { printf "  %-44s %s (guest, %s)\n", $4, $5, $3 }' "$here/pins.txt"

# The hooks' host sides (guest.d/NAME.host): `prepare DIR` before the
# initramfs is built (DIR lands in the guest as /zt/data/NAME), `check
# RESULTS DIR` after each kernel's run (prints RESULT lines).
for h in "$here"/guest.d/*.host; do
	[ -x "$h" ] || continue
	n=$(basename "$h" .host)
	rm -rf "$vm/hostdata/$n" && mkdir -p "$vm/hostdata/$n"
	"$h" prepare "$vm/hostdata/$n" >"$vm/hostdata/$n.log" 2>&1 ||
		die "$h prepare failed: $(tail -n 3 "$vm/hostdata/$n.log")"
done

# One kernel's run, start to verdict: its output on stdout, its summary line
# in $vm/<series>/summary (absent if the run died).
run_kernel() { # series
	local k=$1
	local d=$vm/$k
	. "$d/env.sh"
	t0=$(date +%s)
	ko=$top/build/kernel/$k/zynqtag.ko
	[ -f "$ko" ] || die "$ko missing (make kernel)"
	[ -f "${ko%/*}/v4l2loopback/v4l2loopback.ko" ] || die "${ko%/*}/v4l2loopback/v4l2loopback.ko missing (make kernel)"
	echo "vm-test $k: building the initramfs"
	build_initramfs "$k" || die "initramfs for $k failed"

	# the virt machine's tree plus the model's node, from devicetree/.
	# -nodefaults everywhere: QEMU's default NIC wants an option ROM
	# (efi-virtio.rom, from ipxe-qemu) that a minimal machine lacks.
	rm -f "$d/base.dtb" "$d/vm.dtb"
	qemu-system-arm -M virt,dumpdtb="$d/base.dtb" -cpu cortex-a15 -m 512 -smp "$QEMU_SMP" \
		-nodefaults -display none >"$d/dumpdtb.log" 2>&1 ||
		die "cannot dump the virt dtb: $(cat "$d/dumpdtb.log")"
	# three nodes: the model with a reset line (PL061 line 0), the model
	# without one, and the core compatible (backed by the model in the
	# guest: bench_model=1) with FCLK0's stand-in and a reset line
	gen=$top/devicetree/vm/make-vm-dtb.sh
	{ "$gen" --reset-gpio 0 "$d/base.dtb" "$d/vm1.dtb" &&
		"$gen" --addr 0x0b010000 --spi 201 "$d/vm1.dtb" "$d/vm2.dtb" &&
		"$gen" --addr 0x0b020000 --spi 202 --compatible zynqtag,fpga-core-1.0 \
			--reset-gpio 1 --clock-hz 142857142 "$d/vm2.dtb" "$d/vm.dtb"; } >"$d/dtb.log" 2>&1 ||
		die "make-vm-dtb.sh failed: $(cat "$d/dtb.log")"
	rm -f "$d/vm1.dtb" "$d/vm2.dtb"

	rm -rf "$d/results" "$d/out.img"
	mkdir -p "$d/results"
	truncate -s 64M "$d/out.img"
	echo "vm-test $k: booting $ZT_KVER (console: build/vm/$k/console.log)"
	tmo=$QEMU_TIMEOUT
	[ "$k" != debug ] || tmo=$QEMU_TIMEOUT_DEBUG
	timeout -k 10 "$tmo" qemu-system-arm -M virt -cpu cortex-a15 -m 512 -smp "$QEMU_SMP" \
		-nodefaults -kernel "$d/root/boot/vmlinuz-$ZT_KVER" -initrd "$d/initrd.gz" -dtb "$d/vm.dtb" \
		-append "console=ttyAMA0 cma=128M panic=-1 loglevel=6 log_buf_len=1M zt.kernel=$k" \
		-drive file="$d/out.img",if=none,format=raw,id=out -device virtio-blk-device,drive=out \
		-display none -monitor none -serial file:"$d/console.log" -no-reboot 2>"$d/qemu.log"
	qrc=$?
	if [ $qrc -ne 0 ] || [ -s "$d/qemu.log" ]; then
		echo "vm-test $k: qemu-system-arm said (exit $qrc):" >&2
		sed 's/^/  /' "$d/qemu.log" >&2
	fi
	tar -xf "$d/out.img" -C "$d/results" 2>/dev/null
	res=$d/results/results
	if [ ! -s "$res" ]; then
		# no results disk: fall back on the console's RESULT lines
		grep -a '^RESULT ' "$d/console.log" >"$d/results/results" 2>/dev/null
	fi
	[ $qrc -eq 0 ] || echo "RESULT qemu FAIL exit $qrc (timeout ${tmo}s?)" >>"$res"
	grep -aq 'ZT-GUEST: all checks run' "$d/console.log" ||
		echo "RESULT guest-complete FAIL the guest did not finish its checks" >>"$res"
	# The serial console from boot to power-off: every report the kernel
	# printed (KASAN, lockdep, DMA-API, WARN, BUG, oops), also those the
	# guest's own dmesg check cannot see (a guest that hung or died before
	# it, a report after it, a ring buffer that wrapped).
	zt_reports "$d/console.log" >"$d/results/console-reports.txt"
	crep=$(zt_reports_detail "$d/console.log")
	if [ -z "$crep" ]; then
		echo "RESULT kernel-log PASS no kernel report on the serial console ($(wc -l <"$d/console.log") lines)" >>"$res"
	else
		echo "RESULT kernel-log FAIL $crep (all: build/vm/$k/results/console-reports.txt)" >>"$res"
	fi

	# the pipeline's planes against the CPU backend, byte for byte
	while read -r _ name fmt sigma size; do
		ref=$d/results/ref-$name
		mkdir -p "$ref"
		s=$(printf '%d.%02d' $((sigma / 100)) $((sigma % 100)))
		if ! "$planes_tool" --raw --gray-raw ${W}x${H} --sigma "$s" --out "$ref" "$frame" >"$ref/log" 2>&1; then
			echo "RESULT $name FAIL zynqtag-planes failed: $(tail -n 1 "$ref/log")" >>"$res"
			continue
		fi
		base=$ref/$(basename "$frame" .raw)
		if [ "$fmt" = ZTMT ]; then
			cat "$base.mag.raw" "$base.theta.raw" >"$ref/expected"
		else
			cat "$base.blur.raw" >"$ref/expected"
		fi
		if cmp -s "$ref/expected" "$d/results/$name.raw"; then
			echo "RESULT $name PASS $fmt sigma $s: $size bytes identical to the CPU backend" >>"$res"
		else
			echo "RESULT $name FAIL $fmt sigma $s: differs from the CPU backend ($(cmp "$ref/expected" "$d/results/$name.raw" 2>&1 | head -n 1))" >>"$res"
		fi
	done < <(cat "$d/results/pipelines" 2>/dev/null)
	[ -s "$d/results/pipelines" ] || echo "RESULT pipeline FAIL no pipeline output came back" >>"$res"
	for h in "$here"/guest.d/*.host; do
		[ -x "$h" ] || continue
		n=$(basename "$h" .host)
		"$h" check "$d/results" "$vm/hostdata/$n" >"$d/results/host-$n.out" 2>"$d/results/host-$n.log" ||
			echo "RESULT host-$n FAIL rc=$?: $(tail -n 2 "$d/results/host-$n.log" | tr '\n' ' ')" >>"$res"
		grep '^RESULT ' "$d/results/host-$n.out" >>"$res"
	done

	# GStreamer's v4l2convert (GREY in, GREY out: the blurred frame) against
	# the CPU backend, frame by frame, on the frames videotestsrc made
	if [ -s "$d/results/gst" ] && read -r _ gw gh gsig gn <"$d/results/gst"; then
		gs=$(printf '%d.%02d' $((gsig / 100)) $((gsig % 100)))
		fsz=$((gw * gh)) gok=0
		mkdir -p "$d/results/ref-gst"
		for ((i = 0; i < gn; i++)); do
			f=$d/results/ref-gst/frame$i
			dd if="$d/results/gst-in.raw" of="$f.raw" bs=$fsz skip=$i count=1 status=none
			dd if="$d/results/gst-out.raw" of="$f.out" bs=$fsz skip=$i count=1 status=none
			"$planes_tool" --raw --gray-raw ${gw}x${gh} --sigma "$gs" --out "$d/results/ref-gst" "$f.raw" \
				>"$f.log" 2>&1 && [ -s "$f.out" ] && cmp -s "$d/results/ref-gst/frame$i.blur.raw" "$f.out" &&
				gok=$((gok + 1))
		done
		if [ "$gok" = "$gn" ] && [ "$gn" -gt 0 ]; then
			echo "RESULT gst-v4l2convert PASS ${gw}x${gh} GRAY8 sigma $gs: $gn frames identical to the CPU backend" >>"$res"
		else
			echo "RESULT gst-v4l2convert FAIL ${gw}x${gh} sigma $gs: $gok of $gn frames identical to the CPU backend" >>"$res"
		fi
	fi

	sed 's/^/  /' "$res"
	np=$(grep -c '^RESULT [^ ]* PASS' "$res")
	nf=$(grep -c '^RESULT [^ ]* FAIL' "$res")
	comp=$(sed -n 's/^Total for .*: \([0-9]*\), Succeeded: \([0-9]*\), Failed: \([0-9]*\), Warnings: \([0-9]*\)/\1 tests, \3 failed, \4 warnings/p' "$d/results/compliance.total" 2>/dev/null)
	compv=$(sed -n 's/^v4l2-compliance \([0-9.]*\).*/\1/p' "$d/results/compliance.log" 2>/dev/null | head -n 1)
	t=$(($(date +%s) - t0))
	if [ "$nf" -eq 0 ] && [ "$np" -gt 0 ]; then verdict=PASS; else verdict=FAIL; fi
	echo "vm-test $k ($ZT_KVER): $verdict, $np passed, $nf failed; v4l2-compliance ${compv:-?} -s -e vivid: ${comp:-none}; ${t}s" >"$d/summary"
}

# The kernels run side by side (ZT_VM_PARALLEL=0: one after the other): a
# guest keeps about one host core busy (its test programs run one at a
# time), so two guests on two cores take the time of one. Each run's output
# is printed whole, in the order of the arguments.
fail=0
if [ "${ZT_VM_PARALLEL:-1}" = 1 ] && [ $# -gt 1 ]; then
	for k in "$@"; do
		rm -f "$vm/$k/summary"
		echo "vm-test $k: started (output: build/vm/$k/run.log)"
		run_kernel "$k" >"$vm/$k/run.log" 2>&1 &
	done
	wait
	for k in "$@"; do cat "$vm/$k/run.log"; done
else
	for k in "$@"; do
		rm -f "$vm/$k/summary"
		run_kernel "$k"
	done
fi
for k in "$@"; do
	if [ -s "$vm/$k/summary" ]; then
		cat "$vm/$k/summary"
	else
		echo "vm-test $k: FAIL, the run stopped before its verdict"
	fi
	grep -q '^vm-test [^ ]* ([^)]*): PASS' "$vm/$k/summary" 2>/dev/null || fail=1
done
exit $fail
