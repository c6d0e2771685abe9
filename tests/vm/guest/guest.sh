#!/bin/sh
# The VM bench's tests, run inside the guest as root (busybox sh). Results:
# "RESULT <name> PASS|FAIL <detail>" lines in /out/results, logs in /out/.
set -u
K=$(sed -n 's/.*zt\.kernel=\([^ ]*\).*/\1/p' /proc/cmdline)
OUT=/out
STRESS=/zt/bin/zt-stress
MOD=/lib/modules/zt/zynqtag.ko
# bench_model=1: the core-compatible node (b020000) is backed by the model
MODARGS=bench_model=1
DRV=/sys/bus/platform/drivers/zynqtag
# The bench's three nodes (devicetree/vm/make-vm-dtb.sh, run.sh): the model
# with a reset line, the model without one, the core compatible (model-
# backed, FCLK0 stand-in at 142857142 Hz, reset line).
P_MAIN=b000000.zynqtag
P_NR=b010000.zynqtag
P_CORE=b020000.zynqtag
# the debug kernel (KASAN, lockdep, DMA-API debugging) runs everything
# several times slower: the longest waits (compliance, hooks) get 5 times
# theirs there
SLOW=1
[ "$K" = debug ] && SLOW=5
: >$OUT/results

result() { # name PASS|FAIL detail...
	n=$1 s=$2
	shift 2
	echo "RESULT $n $s $*" | tee -a $OUT/results
}
# check name timeout cmd...: PASS when cmd exits 0 within timeout
check() {
	n=$1 t=$2
	shift 2
	s0=$(date +%s)
	timeout "$t" "$@" >$OUT/$n.log 2>&1
	rc=$?
	d=$(($(date +%s) - s0))
	if [ $rc -eq 0 ]; then
		result "$n" PASS "${d}s"
	else
		result "$n" FAIL "rc=$rc ${d}s: $(tail -n 3 $OUT/$n.log | tr '\n' ' ')"
	fi
	return $rc
}

find_node() { # driver-name-prefix -> /dev/videoN
	for d in /sys/class/video4linux/video*; do
		[ -e "$d/name" ] || continue
		case "$(cat $d/name)" in "$1"*) echo /dev/${d##*/}; return 0 ;; esac
	done
	return 1
}
# the video node of a platform device
node_of() {
	for d in /sys/bus/platform/devices/$1/video4linux/video*; do
		[ -e "$d" ] && echo /dev/${d##*/} && return 0
	done
	return 1
}
wait_node() { # [pdev]
	i=0
	while ! node_of ${1:-$P_MAIN} >/dev/null && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
	node_of ${1:-$P_MAIN}
}
stat_of() { # pdev key
	sed -n "s/^$2 //p" /sys/kernel/debug/zynqtag/$1/stats
}

# --- modules ---
modprobe videobuf2-dma-contig && modprobe v4l2-mem2mem
if ! insmod $MOD $MODARGS; then
	result load FAIL "insmod failed"
	exit 1
fi
DEV=$(wait_node) || { result load FAIL "no zynqtag video node"; exit 1; }
PDEV=$P_MAIN
DBG=/sys/kernel/debug/zynqtag/$PDEV
DEV_NR=$(wait_node $P_NR)
DEV_CORE=$(wait_node $P_CORE)
result load PASS "$DEV $PDEV, $DEV_NR $P_NR, $DEV_CORE $P_CORE"
# vivid (DMABUF exporter, allocators=1: dma-contig) and vgem, for the
# compliance run with -e and the hooks
modprobe vivid n_devs=1 node_types=0x1 allocators=1
VIVID=$(find_node vivid) || VIVID=
modprobe vgem
# CMA in use, for the leak check at the end (page cache dropped first: it
# may sit in CMA pageblocks)
cma_free() {
	sync
	echo 3 >/proc/sys/vm/drop_caches
	sed -n 's/^CmaFree: *\([0-9]*\) kB/\1/p' /proc/meminfo
}
CMA0=$(cma_free)

# --- v4l2-compliance ---
# One pass: -s -e with vivid as the DMABUF exporter runs every test -s runs
# plus the DMABUF import ones. v4l-utils comes from Debian 13 (pinned in
# tests/vm/pins.txt) so it knows every field the kernels under test fill in:
# 0 failures and 0 warnings, no exceptions.
compliance() { # name args...
	n=$1
	shift
	timeout $((600 * SLOW)) v4l2-compliance "$@" >$OUT/$n.log 2>&1
	rc=$?
	tot=$(grep '^Total for' $OUT/$n.log | tail -n 1)
	echo "$tot" >$OUT/$n.total
	fails=$(echo "$tot" | sed -n 's/.*Failed: \([0-9]*\).*/\1/p')
	warns=$(echo "$tot" | sed -n 's/.*Warnings: \([0-9]*\).*/\1/p')
	ver=$(sed -n 's/^v4l2-compliance \([0-9.]*\).*/\1/p' $OUT/$n.log | head -n 1)
	if [ -z "$fails" ]; then
		result "$n" FAIL "no totals (rc=$rc): $(tail -n 3 $OUT/$n.log | tr '\n' ' ')"
	elif [ "$fails" != 0 ] || [ "$warns" != 0 ] || [ $rc -ne 0 ]; then
		result "$n" FAIL "v4l2-compliance $ver: $tot (rc=$rc): $(grep -E 'fail:|warn:' $OUT/$n.log | head -n 5 | tr '\n' ' ')"
	else
		result "$n" PASS "v4l2-compliance $ver: $tot"
	fi
}
if [ -z "$VIVID" ]; then
	result compliance FAIL "vivid did not load: no DMABUF exporter for v4l2-compliance -e"
else
	compliance compliance -d "$DEV" -s -e "$VIVID"
fi

# --- v4l2-ctl pipeline: planes to files, compared on the host ---
W=320 H=240
pipeline() { # name capfmt sigma
	timeout 120 v4l2-ctl -d "$DEV" \
		--set-fmt-video-out=width=$W,height=$H,pixelformat=GREY \
		--set-fmt-video=width=$W,height=$H,pixelformat=$2 \
		--set-ctrl=blur_sigma_1_100_pixel=$3 \
		--stream-out-mmap=2 --stream-mmap=2 --stream-count=1 \
		--stream-from=/zt/data/frame.raw --stream-to=$OUT/$1.raw >$OUT/$1.log 2>&1
	rc=$?
	sz=$(wc -c <$OUT/$1.raw 2>/dev/null || echo 0)
	# compared on the host; here only that it ran and wrote something
	if [ $rc -eq 0 ] && [ "$sz" -gt 0 ]; then
		echo "PIPELINE $1 $2 $3 $sz" >>$OUT/pipelines
		result "$1-run" PASS "$2 sigma $3: $sz bytes"
	else
		result "$1-run" FAIL "rc=$rc size $sz: $(tail -n 2 $OUT/$1.log | tr '\n' ' ')"
	fi
}
pipeline pipe-ztmt ZTMT 80
pipeline pipe-grey GREY 150
pipeline pipe-ztmt-s0 ZTMT 0

# --- stress ---
check stress-8ctx 600 $STRESS multi "$DEV" 8 100
check stress-streamcycles 600 $STRESS cycles "$DEV" 200
check stress-closemid 300 $STRESS closemid "$DEV" 30

# runtime PM: with nothing streaming the clock is gated (autosuspend 100 ms)
sleep 1
st=$(cat /sys/bus/platform/devices/$PDEV/power/runtime_status)
if [ "$st" = suspended ]; then
	result runtime-pm PASS "idle: $st"
else
	result runtime-pm FAIL "idle: $st"
fi

# faults the model injects, each followed by correct frames
for f in never late late-watchdog spurious; do
	check fault-$f 120 $STRESS fault "$DEV" "$DBG" $f
done

# unbind and rebind with a file handle open and streaming
rm -f /tmp/hold.ready
$STRESS hold "$DEV" /tmp/hold.ready >$OUT/unbind-hold.log 2>&1 &
hp=$!
i=0
while [ ! -e /tmp/hold.ready ] && [ $i -lt 300 ]; do sleep 0.1; i=$((i + 1)); done
echo "$PDEV" >$DRV/unbind
i=0
while kill -0 $hp 2>/dev/null && [ $i -lt 300 ]; do sleep 0.1; i=$((i + 1)); done
if kill -0 $hp 2>/dev/null; then
	kill -9 $hp
	hrc=timeout
else
	wait $hp
	hrc=$?
fi
echo "$PDEV" >$DRV/bind
DEV=$(wait_node)
if [ "$hrc" = 0 ] && [ -n "$DEV" ] && timeout 60 $STRESS check "$DEV" 64 48 ZTMT 80 3 >>$OUT/unbind-hold.log 2>&1; then
	result unbind-rebind PASS "open handle got $(sed -n 's/.*errno [0-9]* (\(.*\))/\1/p' $OUT/unbind-hold.log | head -n 1), then ENODEV; rebound as $DEV"
else
	result unbind-rebind FAIL "hold rc=$hrc dev=$DEV: $(tail -n 3 $OUT/unbind-hold.log | tr '\n' ' ')"
fi

# 50 rmmod/insmod cycles, then correct frames
ok=0
for i in $(seq 50); do
	rmmod zynqtag || break
	insmod $MOD $MODARGS || break
	wait_node >/dev/null || break
	ok=$((ok + 1))
done
DEV=$(wait_node)
if [ $ok -eq 50 ] && timeout 60 $STRESS check "$DEV" 64 48 GREY 80 3 >$OUT/rmmod.log 2>&1; then
	result rmmod-insmod PASS "50 cycles"
else
	result rmmod-insmod FAIL "$ok of 50 cycles: $(tail -n 2 $OUT/rmmod.log 2>/dev/null | tr '\n' ' ')"
fi
PDEV=$(basename "$(readlink -f /sys/class/video4linux/${DEV#/dev/}/device)")

# the nodes may have new numbers after the reloads
DEV=$(wait_node)
DEV_NR=$(wait_node $P_NR)
DEV_CORE=$(wait_node $P_CORE)

# --- the real-core path (zynqtag,fpga-core-1.0 backed by the model) ---
# probe: reset pulse, identification run, IDENT/VERSION, the clock rate
# checked against assigned-clock-rates; frames through the core's path;
# the watchdog budget it computes for them (200 ms + 4 cycles per pixel
# at 142857142 Hz: 64x48 -> 201 ms; 2048x2048 would be 318 ms); a hung
# job recovered by its reset line within that budget.
if [ -z "$DEV_CORE" ]; then
	result core-probe FAIL "the core node did not bind: $(dmesg | grep $P_CORE | tail -n 2 | tr '\n' ' ')"
else
	id=$(stat_of $P_CORE ident) ver=$(stat_of $P_CORE version) hz=$(stat_of $P_CORE clk_hz)
	rl=$(stat_of $P_CORE reset_line) rs=$(stat_of $P_CORE resets)
	if [ "$id" = 0x5a544147 ] && [ "$ver" = 0x10000 ] && [ "$hz" = 142857142 ] && [ "$rl" = 1 ] && [ "$rs" -ge 1 ]; then
		result core-probe PASS "ident $id version $ver ap_clk $hz Hz, reset pulsed at probe"
	else
		result core-probe FAIL "ident $id version $ver clk $hz reset_line $rl resets $rs"
	fi
	check core-frames 120 $STRESS check "$DEV_CORE" 64 48 ZTMT 80 5
	b=$(stat_of $P_CORE budget_ms)
	if [ "$b" = 201 ]; then
		result core-budget PASS "64x48 at 142857142 Hz: $b ms"
	else
		result core-budget FAIL "64x48 at 142857142 Hz: $b ms, want 201"
	fi
	check core-fault-never 120 $STRESS fault "$DEV_CORE" /sys/kernel/debug/zynqtag/$P_CORE never
fi

# --- a node without reset-gpios ---
DBG_NR=/sys/kernel/debug/zynqtag/$P_NR
if [ -z "$DEV_NR" ]; then
	result noreset-late FAIL "no node for $P_NR"
else
	check noreset-late 120 $STRESS noreset "$DEV_NR" $DBG_NR late
	n0=$(dmesg | grep -c "$P_NR: core .*device disabled")
	check noreset-dead 120 $STRESS noreset "$DEV_NR" $DBG_NR dead
	n1=$(dmesg | grep -c "$P_NR: core .*device disabled")
	if [ $((n1 - n0)) = 1 ]; then
		result noreset-dead-log PASS "one log line: $(dmesg | grep "$P_NR: core .*device disabled" | tail -n 1 | cut -c1-160)"
	else
		result noreset-dead-log FAIL "$((n1 - n0)) 'device disabled' lines"
	fi
	# a rebind brings a fresh device (the model is re-created)
	echo $P_NR >$DRV/unbind && echo $P_NR >$DRV/bind
	DEV_NR=$(wait_node $P_NR)
	if [ -n "$DEV_NR" ] && [ "$(stat_of $P_NR dead)" = 0 ] &&
		timeout 60 $STRESS check "$DEV_NR" 64 48 GREY 80 2 >$OUT/noreset-rebind.log 2>&1; then
		result noreset-rebind PASS "rebound as $DEV_NR, frames correct"
	else
		result noreset-rebind FAIL "$(tail -n 2 $OUT/noreset-rebind.log 2>/dev/null | tr '\n' ' ')"
	fi
fi

# --- contexts do not share a lock ---
check closestall 120 $STRESS closestall "$DEV" "$DBG"

# --- CPU-cached CAPTURE planes: vb2's syncs cost, frames right both ways ---
check cachecost 300 $STRESS cachecost "$DEV" 320 240 8 3 &&
	result cachecost-figures PASS "$(grep -v '^$' $OUT/cachecost.log | tr -s ' ' | tr '\n' ';')"

# --- unbind with many contexts asleep in DQBUF ---
rm -f /tmp/sleep.ready
$STRESS sleepers "$DEV" 4 /tmp/sleep.ready >$OUT/unbind-sleepers.log 2>&1 &
sp=$!
i=0
while [ ! -e /tmp/sleep.ready ] && [ $i -lt 300 ]; do sleep 0.1; i=$((i + 1)); done
echo "$PDEV" >$DRV/unbind
i=0
while kill -0 $sp 2>/dev/null && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
if kill -0 $sp 2>/dev/null; then
	kill -9 $sp
	src=timeout
	pkill -9 -f "zt-stress sleepers" 2>/dev/null
else
	wait $sp
	src=$?
fi
echo "$PDEV" >$DRV/bind
DEV=$(wait_node)
if [ "$src" = 0 ] && [ -n "$DEV" ]; then
	result unbind-sleepers PASS "4 contexts woken by the unbind: $(grep -c woke $OUT/unbind-sleepers.log) woke"
else
	result unbind-sleepers FAIL "rc=$src (sleepers still asleep 10 s after the unbind?): $(tail -n 3 $OUT/unbind-sleepers.log | tr '\n' ' ')"
fi

# Nothing leaked by all of the above, every handle being closed now: the
# driver's own objects (debugfs "live": devices are freed at the last close
# after an unbind) and, for information, CMA (not exact: freed pages may sit
# in per-cpu lists).
live=$(tr '\n' ' ' </sys/kernel/debug/zynqtag/live)
if [ "$live" = "devices 3 contexts 0 " ]; then
	result no-leak PASS "$live; CmaFree ${CMA0} -> $(cma_free) kB"
else
	result no-leak FAIL "$live (want devices 3 contexts 0)"
fi

# the hooks get the node with a reset line alone
for p in $P_NR $P_CORE; do [ -e $DRV/$p ] && echo $p >$DRV/unbind; done

# --- GStreamer: v4l2convert drives the device (GREY to GREY, the blur) ---
# Debian's gst-launch-1.0 and v4l2 plugin, nothing of ours: videotestsrc's
# frames go through v4l2convert (passthrough off: the caps are the same on
# both sides) with the sigma set by extra-controls; the input frames are
# kept (tee) and the host compares the output with the CPU backend.
if [ -x /usr/bin/gst-launch-1.0 ]; then
	export GST_PLUGIN_SYSTEM_PATH=/usr/lib/gstreamer-1.0 GST_REGISTRY=/tmp/gst-registry.bin HOME=/tmp
	GW=640 GH=480 GSIG=150 GN=3
	timeout 300 gst-launch-1.0 -q \
		videotestsrc num-buffers=$GN pattern=circular ! video/x-raw,format=GRAY8,width=$GW,height=$GH,framerate=30/1 ! \
		tee name=t ! queue ! filesink location=$OUT/gst-in.raw \
		t. ! queue ! v4l2convert disable-passthrough=true extra-controls="c,blur_sigma_1_100_pixel=$GSIG" ! \
		video/x-raw,format=GRAY8,width=$GW,height=$GH ! filesink location=$OUT/gst-out.raw >$OUT/gst.log 2>&1
	rc=$?
	osz=$(wc -c <$OUT/gst-out.raw 2>/dev/null || echo 0)
	if [ $rc -eq 0 ] && [ "$osz" = $((GW * GH * GN)) ]; then
		echo "GST $GW $GH $GSIG $GN" >$OUT/gst
		result gst-run PASS "gst-launch-1.0 ... v4l2convert ...: $GN frames, $osz bytes (compared on the host)"
	else
		result gst-run FAIL "rc=$rc, $osz bytes: $(grep -v '^$' $OUT/gst.log | tail -n 3 | tr '\n' ' ')"
	fi
	unset GST_PLUGIN_SYSTEM_PATH GST_REGISTRY
else
	result gst-run FAIL "no gst-launch-1.0 in the guest (tests/vm/fetch.sh fetches GStreamer)"
fi

# --- hooks of other components: tests/vm/guest.d/*.sh ---
export ZT_KERNEL=$K ZT_VIDEO=$DEV ZT_VIVID=$VIVID ZT_BIN=/opt/zt/bin ZT_MODULE=$MOD ZT_PDEV=$PDEV
export LD_LIBRARY_PATH=/opt/zt/lib
for h in /zt/guest.d/*.sh; do
	[ -e "$h" ] || continue
	n=$(basename "$h" .sh)
	s0=$(date +%s)
	ZT_SLOW=$SLOW timeout $((180 * SLOW)) sh "$h" >$OUT/hook-$n.log 2>&1
	rc=$?
	d=$(($(date +%s) - s0))
	if [ $rc -eq 0 ]; then
		result "hook-$n" PASS "${d}s"
	else
		result "hook-$n" FAIL "rc=$rc ${d}s: $(tail -n 3 $OUT/hook-$n.log | tr '\n' ' ')"
	fi
	# a hook must leave the device loaded and bound
	find_node zynqtag >/dev/null || { insmod $MOD $MODARGS 2>/dev/null; echo "$PDEV" >$DRV/bind 2>/dev/null; }
done
unset LD_LIBRARY_PATH

# --- the kernel log: no oops, WARN, BUG, KASAN, lockdep or DMA-API report ---
# The patterns are guest/reports.sh's, shared with run.sh (which scans the
# serial console of the whole boot too). Every report line goes to
# /out/kernel-reports.txt, the first ones into the result's detail.
. /zt/reports.sh
dmesg >$OUT/dmesg-final.txt
# What this kernel can report at all: KASAN, lockdep and DMA-API debugging
# are only in the debug kernel (make vm-test KERNELS=debug); Debian's
# kernels report only oopses, WARNs, BUGs, list corruption and hung tasks.
can="oops/WARN/BUG"
# KASAN's line: "KernelAddressSanitizer initialized" (mm/kasan), "Kernel
# address sanitizer initialized" (ARM's own, arch/arm/mm/kasan_init.c)
dbg=
grep -qiE 'Kernel ?Address ?Sanitizer initialized' $OUT/dmesg-final.txt && dbg="$dbg, KASAN"
[ -e /proc/lockdep ] && dbg="$dbg, lockdep"
[ -d /sys/kernel/debug/dma-api ] && dbg="$dbg, DMA-API debug"
can="$can${dbg:-" (no KASAN, lockdep or DMA-API debug in this kernel)"}"
zt_reports $OUT/dmesg-final.txt >$OUT/kernel-reports.txt
bad=$(zt_reports_detail $OUT/dmesg-final.txt)
dmaerr=$(cat /sys/kernel/debug/dma-api/error_count 2>/dev/null)
if [ -n "$dmaerr" ] && [ "$dmaerr" != 0 ]; then
	bad="$bad; DMA-API error_count $dmaerr"
fi
if [ -z "$bad" ]; then
	result dmesg PASS "nothing reported; this kernel reports: $can"
else
	result dmesg FAIL "$bad"
fi
echo "ZT-GUEST: all checks run"
