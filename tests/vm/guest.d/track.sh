#!/bin/sh
# zynqtag-track's guest hook of the VM bench: a real V4L2 capture device in,
# the zynqtag driver (hardware model) for the planes, MAVLink over UDP out.
#
# vivid is reloaded with a video output node (node_types=0x101); its HDMI
# output is looped to its HDMI capture input (loop_video), and v4l2-ctl plays
# the rendered scenes (/zt/data/track, made by guest.d/track.host prepare) into
# the output, so zynqtag-track reads them from vivid's capture node with the
# capture buffers' own timestamps. zt-udp-recv records the datagrams; the
# host decodes them with node-mavlink (track.host check).
#   1. the loop carries the frames byte for byte (a captured frame is one of them)
#   2. zynqtag-track, --backend v4l2: runs, says it uses the zynqtag node, sends
#   3. faults: the zynqtag device unbound mid-run (falls back to the CPU and says
#      so), vivid unbound mid-run (reports, retries, carries on), exit 0
# vivid is put back as the bench loaded it (node_types=0x1, allocators=1).
set -u
bin=${ZT_BIN:-/opt/zt/bin}
data=/zt/data/track
out=/out/track
mkdir -p $out
rc=0
pass() { echo "check $1: PASS ${2:-}"; }
fail() { echo "check $1: FAIL ${2:-}"; rc=1; }
node_of() { # name prefix -> /dev/videoN
	for d in /sys/class/video4linux/video*; do
		case "$(cat $d/name 2>/dev/null)" in "$1"*) echo /dev/${d##*/}; return 0 ;; esac
	done
	return 1
}
restore_vivid() {
	rmmod vivid 2>/dev/null
	modprobe vivid n_devs=1 node_types=0x1 allocators=1
}
[ -x $bin/zynqtag-track ] || { echo "track: $bin/zynqtag-track not found (make armhf)"; exit 1; }
[ -s $data/frames.raw ] || { echo "track: $data/frames.raw missing (track.host prepare)"; exit 1; }
cam=$(cat $data/camera)

ifconfig lo 127.0.0.1 up 2>/dev/null || ip link set lo up

rmmod vivid || { echo "track: cannot unload vivid"; exit 1; }
modprobe vivid n_devs=1 node_types=0x101 allocators=1 || { restore_vivid; echo "track: vivid with an output node did not load"; exit 1; }
sleep 1
CAP=$(node_of vivid-000-vid-cap) && OUTN=$(node_of vivid-000-vid-out) || { restore_vivid; echo "track: vivid nodes not found"; exit 1; }
echo "vivid capture $CAP, output $OUTN"
# HDMI in and out, 640x480p60 on both, GREY on both, no OSD text, loop on
v4l2-ctl -d $CAP -i 3 >/dev/null && v4l2-ctl -d $OUTN -o 1 >/dev/null
idx=$(v4l2-ctl -d $CAP --list-dv-timings | awk '/Index:/{i=$2} /Active width: 640$/{w=1} /Active height: 480$/{if (w) {print i; exit}} /Index:/{w=0}')
echo "640x480 DV timings index: ${idx:-none}"
v4l2-ctl -d $CAP --set-dv-bt-timings index=${idx:-0} && v4l2-ctl -d $OUTN --set-dv-bt-timings index=${idx:-0}
v4l2-ctl -d $CAP --set-fmt-video=width=640,height=480,pixelformat=GREY
v4l2-ctl -d $OUTN --set-fmt-video-out=width=640,height=480,pixelformat=GREY
v4l2-ctl -d $CAP -c osd_text_mode=2
# The loop: vivid up to 6.7 has a loop_video control; later kernels connect
# an input to an output with a menu control on the capture node
# (hdmi_..._is_connected_to), the output's entry chosen from its menu.
if ! v4l2-ctl -d $CAP -c loop_video=1 2>/dev/null; then
	v4l2-ctl -d $CAP -L >$out/cap-controls.txt 2>&1
	ctl=$(awk '/^[ \t]*hdmi_[0-9a-z_]*connected_to /{print $1; exit}' $out/cap-controls.txt)
	val=$(awk -v c="$ctl" '$1 == c {m=1; next} m && /^[ \t]*[0-9]+: / {if ($0 ~ /[Oo]utput/) {sub(":", "", $1); print $1; exit}} m && !/^[ \t]*[0-9]+: / {m=0}' $out/cap-controls.txt)
	echo "loop: $ctl=$val"
	[ -n "$ctl" ] && [ -n "$val" ] && v4l2-ctl -d $CAP -c "$ctl=$val" ||
		{ cat $out/cap-controls.txt; v4l2-ctl -d $OUTN -L; }
fi
v4l2-ctl -d $CAP --get-fmt-video --get-input | grep -E 'Width|Pixel|Input'
v4l2-ctl -d $OUTN --get-fmt-video-out --get-output | grep -E 'Width|Pixel|Output'

play() {
	v4l2-ctl -d $OUTN --stream-out-mmap=3 --stream-from=$data/frames.raw --stream-loop >$out/play.log 2>&1 &
	PLAY=$!
	sleep 2
}
stop_play() {
	kill $PLAY 2>/dev/null
	wait $PLAY 2>/dev/null
}

# --- 1. the loop is byte-exact ---------------------------------------------------
play
v4l2-ctl -d $CAP --stream-mmap=3 --stream-count=8 --stream-to=/tmp/loop.raw >/dev/null 2>&1
tail -c 307200 /tmp/loop.raw >/tmp/loop-last.raw
same=
for i in 0 1 2; do
	dd if=$data/frames.raw of=/tmp/scene.raw bs=307200 skip=$i count=1 2>/dev/null
	cmp -s /tmp/scene.raw /tmp/loop-last.raw && same=$i
done
if [ -n "$same" ]; then
	pass loop_exact "a captured frame is scene $same byte for byte"
else
	fail loop_exact "the captured frame is none of the scenes ($(wc -c </tmp/loop.raw) bytes captured)"
fi

# --- 2. zynqtag-track on the capture node, planes from the zynqtag driver ----------
$bin/zt-udp-recv 14550 $out/udp.bin 90 2>$out/recv.log &
RECV=$!
sleep 1
t0=$(date +%s)
$bin/zynqtag-track --source $CAP --size 640x480 --pixel-format GREY --backend v4l2=$ZT_VIDEO \
	--camera $cam --tag-size 0.16 --mavlink udp:127.0.0.1:14550 --json $out/track.jsonl \
	--duration 40 --stats 10 --timeout-ms 5000 >$out/track.out 2>$out/track.log
trc=$?
kill $RECV 2>/dev/null
wait $RECV
cat $out/track.log $out/recv.log
[ $trc = 0 ] && pass track_runs "$(($(date +%s) - t0)) s" || fail track_runs "rc $trc"
grep -q "planes on v4l2 $ZT_VIDEO" $out/track.log && pass track_on_zynqtag || fail track_on_zynqtag "$(grep 'planes on' $out/track.log)"
grep '"final": true' $out/track.jsonl | grep -q '"backend": {"kind": "v4l2"' && pass track_stays_on_zynqtag ||
	fail track_stays_on_zynqtag "$(grep -E 'accelerator|falling back' $out/track.log | head -n 2)"
grep -q '"landing_target": {' $out/track.jsonl && pass track_sees_tags || fail track_sees_tags
[ -s $out/udp.bin ] && pass udp_received "$(wc -c <$out/udp.bin) bytes" || fail udp_received

# --- 3. faults: FPGA device gone, camera gone --------------------------------------
drv=/sys/bus/platform/drivers/zynqtag
$bin/zynqtag-track --source $CAP --size 640x480 --pixel-format GREY --backend auto \
	--camera $cam --tag-size 0.16 --mavlink udp:127.0.0.1:14551 --json $out/faults.jsonl \
	--duration 45 --stats 5 >/dev/null 2>$out/faults.log &
TR=$!
sleep 12
echo "$ZT_PDEV" >$drv/unbind
sleep 10
echo "$ZT_PDEV" >$drv/bind
echo vivid.0 >/sys/bus/platform/drivers/vivid/unbind
sleep 6
echo vivid.0 >/sys/bus/platform/drivers/vivid/bind
wait $TR
frc=$?
cat $out/faults.log
[ $frc = 0 ] && pass faults_exit "rc 0" || fail faults_exit "rc $frc"
grep -q "falling back to the CPU" $out/faults.log && pass fpga_gone_fallback || fail fpga_gone_fallback
grep -q "camera failed" $out/faults.log && pass camera_gone_reported || fail camera_gone_reported
grep -q "camera back" $out/faults.log && pass camera_back || fail camera_back
n_after=$(grep -c '"backend": {"kind": "cpu"' $out/faults.jsonl)
[ "$n_after" -gt 0 ] && pass frames_after_fallback "$n_after frames on the CPU" || fail frames_after_fallback
stop_play
[ -e $drv/$ZT_PDEV ] || echo "$ZT_PDEV" >$drv/bind
restore_vivid
echo "track hook: rc=$rc"
exit $rc
