#!/bin/sh
# ACCEL's guest hook of the VM bench: libzynqtag's accelerator API
# against the driver's hardware model, run by busybox sh as root in the guest
# with zynqtag (model), vivid (allocators=1) and vgem loaded. Env from the
# bench: ZT_KERNEL ZT_VIDEO ZT_VIVID ZT_BIN ZT_MODULE ZT_PDEV.
#
#  1. zt-vm-accel all: sync and pipelined bit-exact vs the CPU backend, vivid
#     GREY/NV12 zero-copy (no fallback counted) and YUYV (luma converted and
#     copied, both counted), a vgem dumb buffer refused by the device (clear
#     error, counted fallback), dma heaps (a SKIP result when the kernel has
#     none), unbind under a running pipeline (errors, no crash, no file left
#     open), rebind.
#  2. zt-vm-accel bench: fps and latency per backend (numbers for the report).
#  3. the module removed under a running pipeline: a streaming process gets an
#     error, not a crash; rmmod succeeds once it has closed; insmod brings the
#     device back and it is bit-exact again.
# Exit 0 when everything passed.
set -u
bin=${ZT_BIN:-/opt/zt/bin}/zt-vm-accel
drv=/sys/bus/platform/drivers/zynqtag
rc=0
t0=$(date +%s)
pass() { echo "check $1: PASS ${2:-}"; }
fail() { echo "check $1: FAIL ${2:-}"; rc=1; }

[ -x "$bin" ] || { echo "accel: $bin not found (make armhf builds it)"; exit 1; }

grep -q " /sys/kernel/debug " /proc/mounts || mount -t debugfs none /sys/kernel/debug
"$bin" all >/tmp/zt-accel-all.log 2>&1 || rc=1
cat /tmp/zt-accel-all.log
# A check that could not run here is a SKIP in the bench's results (shown in
# its listing, counted neither as passed nor as failed), not a silent pass.
sed -n 's/^check \([^:]*\): SKIP \(.*\)/RESULT accel-\1 SKIP \2/p' /tmp/zt-accel-all.log |
	tee -a /out/results
"$bin" bench || true

# --- module removed under a running pipeline ------------------------------
rm -f /tmp/zt-stream.ready
"$bin" stream >/tmp/zt-stream.log 2>&1 &
pid=$!
i=0
while [ ! -e /tmp/zt-stream.ready ] && [ $i -lt 30 ]; do sleep 1; i=$((i + 1)); done
if [ -e /tmp/zt-stream.ready ]; then
	pass stream_started "after ${i}s"
else
	fail stream_started "no frame within 30 s"
fi
# With a file handle open the module is in use: rmmod is refused, and the
# kernel must stay sound. Then the device goes (unbind), then the module.
if rmmod zynqtag 2>/tmp/zt-rmmod.err; then
	echo "info: rmmod with the stream's file handle open succeeded"
else
	echo "info: rmmod with the stream's file handle open refused: $(cat /tmp/zt-rmmod.err)"
fi
[ -n "${ZT_PDEV:-}" ] && [ -e "$drv/$ZT_PDEV" ] && echo "$ZT_PDEV" >"$drv/unbind"
i=0
while kill -0 $pid 2>/dev/null && [ $i -lt 30 ]; do sleep 1; i=$((i + 1)); done
if kill -0 $pid 2>/dev/null; then
	kill -9 $pid
	fail module_removed_under_pipeline "the streaming process hung (killed after 30 s)"
	wait $pid
else
	wait $pid
	src=$?
	cat /tmp/zt-stream.log
	if [ $src -eq 3 ]; then
		pass module_removed_under_pipeline "the stream reported the error and exited (rc 3)"
	elif [ $src -ge 128 ]; then
		fail module_removed_under_pipeline "the stream died by signal $((src - 128))"
	else
		fail module_removed_under_pipeline "the stream exited with rc $src"
	fi
fi
if lsmod | grep -q '^zynqtag '; then
	if rmmod zynqtag 2>/tmp/zt-rmmod.err; then
		pass rmmod_after_close
	else
		fail rmmod_after_close "$(cat /tmp/zt-rmmod.err)"
	fi
fi
if insmod "$ZT_MODULE" 2>/tmp/zt-insmod.err; then
	pass insmod
else
	fail insmod "$(cat /tmp/zt-insmod.err)"
fi
# The node may come back under another number: let the library find it
# (within 5 s, or 5 s times the slow factor the bench exports: the debug kernel).
i=0 tries=$((5 * ${ZT_SLOW:-1}))
until ZT_VIDEO= "$bin" sync >/tmp/zt-sync.log 2>&1; do
	i=$((i + 1))
	[ $i -lt $tries ] || break
	sleep 1
done
cat /tmp/zt-sync.log
[ $i -lt $tries ] && pass bitexact_after_reload || fail bitexact_after_reload

echo "accel hook: rc=$rc, $(($(date +%s) - t0)) s"
exit $rc
