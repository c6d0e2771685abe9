#!/bin/sh
# MJPEG through a real V4L2 capture device: v4l2loopback (Debian's
# v4l2loopback-dkms source, pinned in tests/vm/pins.txt, built against the
# bench's kernel by `make kernel`) with zt-mjpeg-out writing the rendered
# scenes as JPEG frames (colour, YCbCr 4:2:0, one write() per frame of exactly
# its bytes, 30 a second) into its output side; zynqtag-track reads its
# capture node as it would a USB webcam's MJPEG stream, decodes each frame to
# gray (libjpeg-turbo), makes the planes on the zynqtag driver and sends
# MAVLink over UDP; the host decodes it with node-mavlink against the scenes'
# truth (mjpeg.host check).
#   1. the capture node offers MJPG 640x480 once the writer runs
#   2. zynqtag-track negotiates MJPG, runs on the zynqtag node, sees the tag in
#      every frame it processes, drops no frame as undecodable
set -u
bin=${ZT_BIN:-/opt/zt/bin}
data=/zt/data/mjpeg
out=/out/mjpeg
ko=/lib/modules/zt/v4l2loopback.ko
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
[ -f $ko ] || { echo "mjpeg: $ko missing (make kernel builds it)"; exit 1; }
for p in zynqtag-track zt-mjpeg-out zt-udp-recv; do
	[ -x $bin/$p ] || { echo "mjpeg: $bin/$p not found (make armhf)"; exit 1; }
done
[ -s $data/scene-0.jpg ] || { echo "mjpeg: $data/scene-0.jpg missing (mjpeg.host prepare)"; exit 1; }
cam=$(cat $data/camera)
ifconfig lo 127.0.0.1 up 2>/dev/null || ip link set lo up

# exclusive_caps: the node is an output until a writer has set the format,
# then a capture device, as a camera is
insmod $ko devices=1 exclusive_caps=1 max_buffers=4 card_label=zt-mjpeg-loopback ||
	{ echo "mjpeg: insmod v4l2loopback failed"; exit 1; }
LB=$(node_of zt-mjpeg-loopback) || { rmmod v4l2loopback; echo "mjpeg: no loopback node"; exit 1; }
echo "v4l2loopback node $LB"
$bin/zt-mjpeg-out $LB 640x480 30 70 $data/scene-0.jpg $data/scene-1.jpg $data/scene-2.jpg \
	>$out/play.log 2>&1 &
PLAY=$!
sleep 2

# --- 1. the capture side offers what the writer set ---------------------------------
v4l2-ctl -d $LB --all >$out/loopback.txt 2>&1
v4l2-ctl -d $LB --list-formats-ext >>$out/loopback.txt 2>&1
cat $out/loopback.txt
grep -q "Video Capture" $out/loopback.txt && grep -q "'MJPG'" $out/loopback.txt &&
	pass loopback_mjpeg_capture || fail loopback_mjpeg_capture "$(cat $out/play.log)"

# --- 2. zynqtag-track on it ----------------------------------------------------------
$bin/zt-udp-recv 14552 $out/udp.bin 60 2>$out/recv.log &
RECV=$!
sleep 1
$bin/zynqtag-track --source $LB --size 640x480 --pixel-format auto --backend v4l2=$ZT_VIDEO \
	--camera $cam --tag-size 0.16 --mavlink udp:127.0.0.1:14552 --json $out/track.jsonl \
	--duration 30 --stats 10 --timeout-ms 5000 >$out/track.out 2>$out/track.log
trc=$?
kill $RECV 2>/dev/null
wait $RECV
kill $PLAY 2>/dev/null
wait $PLAY
cat $out/track.log $out/recv.log $out/play.log
[ $trc = 0 ] && pass track_runs || fail track_runs "rc $trc"
grep -q "source camera $LB (.*MJPG 640x480" $out/track.log && pass track_negotiates_mjpeg ||
	fail track_negotiates_mjpeg "$(grep 'source' $out/track.log | head -n 1)"
grep -q "planes on v4l2 $ZT_VIDEO" $out/track.log && pass track_on_zynqtag || fail track_on_zynqtag "$(grep 'planes on' $out/track.log)"
grep -q '"landing_target": {' $out/track.jsonl && pass track_sees_tags || fail track_sees_tags
grep '"final": true' $out/track.jsonl | grep -q '"source_corrupt": 0,' && pass no_frame_undecodable ||
	fail no_frame_undecodable "$(grep 'undecodable' $out/track.log | head -n 1)"
# every scene holds the tag: a processed frame without it was torn (a buffer
# the driver handed out again while zynqtag-track still read it)
fin=$(grep '"final": true' $out/track.jsonl)
n=$(echo "$fin" | sed -n 's/.*"processed": \([0-9]*\),.*/\1/p')
seen=$(echo "$fin" | sed -n 's/.*"with_target": \([0-9]*\),.*/\1/p')
[ -n "$n" ] && [ "$n" -gt 0 ] && [ "$n" = "$seen" ] && pass every_frame_with_the_tag "$n frames" ||
	fail every_frame_with_the_tag "${seen:-?} of ${n:-?} processed frames"
[ -s $out/udp.bin ] && pass udp_received "$(wc -c <$out/udp.bin) bytes" || fail udp_received
rmmod v4l2loopback || fail loopback_unload
echo "mjpeg hook: rc=$rc"
exit $rc
