#!/bin/sh
# The VM bench's tests, run inside the guest as root (busybox sh). Results:
# "RESULT <name> PASS|FAIL <detail>" lines in /out/results, logs in /out/.
set -u
K=$(sed -n 's/.*zt\.kernel=\([^ ]*\).*/\1/p' /proc/cmdline)
OUT=/out
STRESS=/zt/bin/zt-stress
MOD=/lib/modules/zt/zynqtag.ko
DRV=/sys/bus/platform/drivers/zynqtag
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
wait_node() {
	i=0
	while ! find_node zynqtag >/dev/null && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
	find_node zynqtag
}

# --- modules ---
modprobe videobuf2-dma-contig && modprobe v4l2-mem2mem
if ! insmod $MOD; then
	result load FAIL "insmod failed"
	exit 1
fi
DEV=$(wait_node) || { result load FAIL "no zynqtag video node"; exit 1; }
PDEV=$(basename "$(readlink -f /sys/class/video4linux/${DEV#/dev/}/device)")
DBG=/sys/kernel/debug/zynqtag/$PDEV
result load PASS "$DEV $PDEV"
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
	timeout 600 v4l2-compliance "$@" >$OUT/$n.log 2>&1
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
	result unbind-rebind PASS "open handle got ENODEV, rebound as $DEV"
else
	result unbind-rebind FAIL "hold rc=$hrc dev=$DEV: $(tail -n 3 $OUT/unbind-hold.log | tr '\n' ' ')"
fi

# 50 rmmod/insmod cycles, then correct frames
ok=0
for i in $(seq 50); do
	rmmod zynqtag || break
	insmod $MOD || break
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

# Nothing leaked by all of the above, every handle being closed now: the
# driver's own objects (debugfs "live": devices are freed at the last close
# after an unbind) and, for information, CMA (not exact: freed pages may sit
# in per-cpu lists).
live=$(tr '\n' ' ' </sys/kernel/debug/zynqtag/live)
if [ "$live" = "devices 1 contexts 0 " ]; then
	result no-leak PASS "$live; CmaFree ${CMA0} -> $(cma_free) kB"
else
	result no-leak FAIL "$live (want devices 1 contexts 0)"
fi

# --- hooks of other components: tests/vm/guest.d/*.sh ---
export ZT_KERNEL=$K ZT_VIDEO=$DEV ZT_VIVID=$VIVID ZT_BIN=/opt/zt/bin ZT_MODULE=$MOD ZT_PDEV=$PDEV
export LD_LIBRARY_PATH=/opt/zt/lib
for h in /zt/guest.d/*.sh; do
	[ -e "$h" ] || continue
	n=$(basename "$h" .sh)
	s0=$(date +%s)
	timeout 180 sh "$h" >$OUT/hook-$n.log 2>&1
	rc=$?
	d=$(($(date +%s) - s0))
	if [ $rc -eq 0 ]; then
		result "hook-$n" PASS "${d}s"
	else
		result "hook-$n" FAIL "rc=$rc ${d}s: $(tail -n 3 $OUT/hook-$n.log | tr '\n' ' ')"
	fi
	# a hook must leave the device loaded and bound
	find_node zynqtag >/dev/null || { insmod $MOD 2>/dev/null; echo "$PDEV" >$DRV/bind 2>/dev/null; }
done
unset LD_LIBRARY_PATH

# --- the kernel log: no oops, WARN or BUG ---
dmesg >$OUT/dmesg-final.txt
bad=$(grep -E 'WARNING:|BUG:|Oops|Unable to handle|Internal error|kernel BUG|list_del corruption|refcount_t:|use-after-free|blocked for more than|cut here|Kernel panic' $OUT/dmesg-final.txt | head -n 5)
if [ -z "$bad" ]; then
	result dmesg PASS "no oops/WARN/BUG"
else
	result dmesg FAIL "$(echo "$bad" | tr '\n' ' ')"
fi
echo "ZT-GUEST: all checks run"
