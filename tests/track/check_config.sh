#!/usr/bin/env bash
# zynqtag-track's configuration file: the example (tools/track/track.toml.example,
# paths pointed at a rendered scene) runs; a file gives the same result as the
# same options on the command line; the command line overrides the file; bad
# files stop with status 2 and an error naming the file, the key and the reason;
# the systemd unit passes systemd-analyze verify.
#   check_config.sh BUILD/bin SOURCE_DIR WORK
set -u
bin=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $*"; }
cam=500,500,319.5,239.5,-0.05,0.01,0,0
for i in 0 1 2; do
	"$bin/zynqtag-render" -o f$i.pgm --json f$i.json --size 640x480 --camera $cam \
		--tag tag36h11,3,0.16,0.0$i,0.02,1.$i,5,-10,$i --noise 1 >/dev/null || exit 1
done
cat >camera.yaml <<'Y'
%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 500., 0., 319.5, 0., 500., 239.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.05, 0.01, 0., 0., 0. ]
Y
lt() { grep -c '"landing_target": {' "$1"; }

# the example, with this scene's paths
sed -e "s|^source = .*|source = \"$work/f%d.pgm\"|" -e "s|^calib = .*|calib = \"$work/camera.yaml\"|" \
	-e 's|^mavlink = .*|mavlink = ["udp:127.0.0.1:9"]|' "$src/tools/track/track.toml.example" >example.toml
if "$bin/zynqtag-track" --config example.toml --json ex.jsonl -q 2>err.txt && [ "$(lt ex.jsonl)" = 3 ]; then ok; else bad "the example: $(cat err.txt)"; fi

# file = command line
cat >good.toml <<T
source = "$work/f%d.pgm"
camera = "$cam"
tag-size = ["0.16"]
messages = "landing_target"
T
"$bin/zynqtag-track" --config good.toml --json file.jsonl -q 2>/dev/null
"$bin/zynqtag-track" --source "$work/f%d.pgm" --camera $cam --tag-size 0.16 --messages landing_target --json cli.jsonl -q 2>/dev/null
strip() { sed -e 's/"capture_us": [0-9]*//' -e 's/"time_usec": [0-9]*//' -e 's/"latency_ms": {[^}]*}//' -e 's/"timing_ms": {[^}]*}//' "$1" | grep -v '"stats"'; }
if [ "$(lt file.jsonl)" = 3 ] && [ "$(strip file.jsonl)" = "$(strip cli.jsonl)" ]; then ok; else bad "the file and the command line differ"; fi
# the command line overrides the file
"$bin/zynqtag-track" --config good.toml --messages vision_position_estimate --json over.jsonl -q 2>/dev/null
if grep -q '"landing_target": null, "vision_position_estimate": {' over.jsonl; then ok; else bad "--messages did not override the file"; fi

# angles only (PX4): position_valid 0 in every LANDING_TARGET
"$bin/zynqtag-track" --config good.toml --landing-position false --json angles.jsonl -q 2>/dev/null
if [ "$(grep -c '"position_valid": 0' angles.jsonl)" = 3 ]; then ok; else bad "--landing-position false"; fi

# bad files: status 2, the file, the key and the reason
expect() { # name expected-regex lines...
	local name=$1 re=$2
	shift 2
	printf '%s\n' "source = \"$work/f%d.pgm\"" "camera = \"$cam\"" "tag-size = [\"0.16\"]" "$@" >$name.toml
	"$bin/zynqtag-track" --config $name.toml -q >/dev/null 2>$name.err
	local rc=$?
	if [ $rc = 2 ] && grep -Eq "$re" $name.err; then ok; else bad "$name: rc $rc, stderr: $(cat $name.err)"; fi
}
expect unknown_key "unknown_key.toml: key 'camra': no such option" 'camra = "1"'
expect bad_number "bad_number.toml: key threads: .*many" 'threads = "many"'
expect out_of_range "out_of_range.toml: key threads: expected an integer in 1..64, got '99'" 'threads = 99'
expect bad_link "bad_link.toml: key mavlink: .*'udp:localhost': needs a host and a port" 'mavlink = ["udp:localhost"]'
expect bad_baud "bad_baud.toml: key mavlink: .*baud rate 12345 not one of" 'mavlink = ["serial:/dev/ttyS0:12345"]'
expect bad_extrinsics "bad_extrinsics.toml: key extrinsics: .*R is not a rotation" 'extrinsics = "1,0,0,0,1,0,0,0,2,0,0,0"'
expect bad_family "bad_family.toml: key family: .*unknown family 'tag99h1'" 'family = ["tag99h1"]'
expect bad_size "bad_size.toml: key tag-size: .*'-1' is not a positive size" 'tag-size = ["-1"]'
expect bad_pixel_format "bad_pixel_format.toml: key pixel-format: .*'H264': expected auto, GREY, YUYV, NV12, NV12M, MJPEG or JPEG" 'pixel-format = "H264"'
# the MJPEG and JPEG names are taken (a file source does not use them)
for f in MJPEG MJPG JPEG; do
	if "$bin/zynqtag-track" --config good.toml --pixel-format $f --json pf.jsonl -q 2>pf.err && [ "$(lt pf.jsonl)" = 3 ]; then ok; else bad "--pixel-format $f: $(cat pf.err)"; fi
done
"$bin/zynqtag-track" --config missing.toml -q >/dev/null 2>missing.err
if [ $? = 2 ] && grep -q "missing.toml" missing.err; then ok; else bad "a missing file: $(cat missing.err)"; fi

# faults: a serial port that is not there (retried, counted, reported), a
# UDP peer nobody listens on, a JSON file that cannot be written
"$bin/zynqtag-track" --config good.toml --mavlink serial:$work/no-such-tty:115200 \
	--mavlink udp:127.0.0.1:9 --json faults.jsonl -q 2>faults.err
rc=$?
if [ $rc = 0 ] && grep -q "no-such-tty:115200: open: No such file or directory" faults.err &&
	grep -q '"mavlink_lost": [1-9]' faults.jsonl && [ "$(lt faults.jsonl)" = 3 ]; then ok; else bad "serial port missing: rc $rc: $(cat faults.err)"; fi
"$bin/zynqtag-track" --config good.toml --json /no-such-dir/x.jsonl -q 2>jsonfail.err
rc=$?
if [ $rc = 1 ] && grep -q "/no-such-dir/x.jsonl: No such file or directory" jsonfail.err; then ok; else bad "unwritable JSON: rc $rc: $(cat jsonfail.err)"; fi
"$bin/zynqtag-track" --source $work/none-%d.pgm --camera $cam --tag-size 0.1 -q 2>nosrc.err
rc=$?
if [ $rc = 1 ] && grep -q "none-%d.pgm: no file of the sequence" nosrc.err; then ok; else bad "missing source: rc $rc: $(cat nosrc.err)"; fi
printf 'P5\n640 480\n255\n' >short.pgm
"$bin/zynqtag-track" --source short.pgm --camera $cam --tag-size 0.1 -q 2>short.err
rc=$?
if [ $rc = 1 ] && grep -q "short.pgm: truncated PGM data" short.err; then ok; else bad "truncated PGM: rc $rc: $(cat short.err)"; fi

# the systemd unit, pointed at this build's program
if command -v systemd-analyze >/dev/null; then
	sed "s|^ExecStart=[^ ]*|ExecStart=$bin/zynqtag-track|" "$(dirname "$bin")/tools/track/zynqtag-track.service" >zynqtag-track.service
	if out=$(systemd-analyze verify ./zynqtag-track.service 2>&1) && [ -z "$out" ]; then ok; else bad "systemd-analyze verify: $out"; fi
	grep -q '^Restart=on-failure' zynqtag-track.service && ok || bad "the unit does not restart on failure"
fi
echo "$pass passed, $fail failed"
[ $fail = 0 ]
