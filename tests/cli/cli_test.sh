#!/usr/bin/env bash
# The command-line conventions of the programs (docs/cli.md), as a user
# meets them: --help and --version without side effects, exit codes 0/1/2,
# numbers as people type them, one clear message per unreadable input, the
# JSON layout, and the input checks of zynqtag-planes.
#   cli_test.sh BIN_DIR WORK_DIR
set -uo pipefail
bin=$1
work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
# run CMD...: sets rc, out, err
run() {
	"$@" >out.txt 2>err.txt
	rc=$?
	out=$(cat out.txt)
	err=$(cat err.txt)
}
expect_rc() { [ "$rc" -eq "$1" ] || fail "$2: exit status $rc, expected $1 (stderr: $err)"; }

version=$(sed -n 's/^project(zynqtag VERSION \([0-9.]*\).*/\1/p' "$(dirname "$0")/../../CMakeLists.txt")
"$bin/zynqtag-render" -o scene.png --tag tag36h11,5,0.1,0.02,0.01,0.5,10,-20,30 --margin 1 ||
	fail "zynqtag-render"

for p in zynqtag-detect zynqtag-planes zynqtag-bench zynqtag-render zynqtag-track; do
	run "$bin/$p" --version
	expect_rc 0 "$p --version"
	[ "$out" = "$p $version" ] || fail "$p --version printed '$out', expected '$p $version'"
	run "$bin/$p" --help
	expect_rc 0 "$p --help"
	grep -q "^Usage: $p" out.txt || fail "$p --help: no usage line"
	grep -q -- "--quiet" out.txt || fail "$p --help: no --quiet"
	[ -z "$err" ] || fail "$p --help wrote to stderr: $err"
	mode=; [ $p = zynqtag-bench ] && mode=pose; [ $p = zynqtag-render ] && mode="-o x.png"
	run "$bin/$p" $mode --no-such-option scene.png
	expect_rc 2 "$p --no-such-option"
	grep -q -- "--no-such-option" err.txt || fail "$p: the unknown option is not named: $err"
	run "$bin/$p"
	expect_rc 2 "$p without arguments"
	run "$bin/$p" --quiet --version
	expect_rc 0 "$p --quiet --version"
done

# zynqtag-render: usage errors 2, a run that cannot write its image 1
run "$bin/zynqtag-render" -o x.png --jpeg 101
expect_rc 2 "zynqtag-render --jpeg 101"
grep -q -- "--jpeg: expected an integer in 0..100, got '101'" err.txt || fail "render --jpeg: $err"
run "$bin/zynqtag-render" -o no/such/dir/x.png
expect_rc 1 "zynqtag-render -o no/such/dir/x.png"
run "$bin/zynqtag-render" -o full.png --random-tags tag36h11,500,100,120
grep -q "placed .* of 500 random tags" err.txt || fail "render: no note of a full frame: $err"
run "$bin/zynqtag-render" --quiet -o full.png --random-tags tag36h11,500,100,120
[ -z "$err" ] || fail "zynqtag-render --quiet wrote to stderr: $err"
# zynqtag-bench: every mode refuses an option it does not have
for m in planes negatives; do
	run "$bin/zynqtag-bench" $m --no-such-option
	expect_rc 2 "zynqtag-bench $m --no-such-option"
done
run "$bin/zynqtag-bench" negatives nosuchfamily
expect_rc 2 "zynqtag-bench negatives nosuchfamily"

# zynqtag-bench: each mode's --help prints its options and runs nothing
for m in detect pose planes accel real; do
	run "$bin/zynqtag-bench" $m --help
	expect_rc 0 "zynqtag-bench $m --help"
	grep -q "^Usage: zynqtag-bench $m" out.txt || fail "zynqtag-bench $m --help: $out"
	grep -q "zynqtag-bench $m$" out.txt && fail "zynqtag-bench $m --help ran the bench: $out"
done
run "$bin/zynqtag-bench" pose --frames 2
expect_rc 2 "zynqtag-bench pose --frames 2"
grep -q -- "--frames: expected an integer in 4..1000000, got '2'" err.txt || fail "bench --frames: $err"
run "$bin/zynqtag-bench" nosuchmode
expect_rc 2 "zynqtag-bench nosuchmode"
# bench JSON: numbers as numbers, no NaN (pose has rows without an angle)
"$bin/zynqtag-bench" pose --frames 4 --rounds 1 --json >bench.json 2>err.txt
python3 - bench.json <<'PY' || fail "zynqtag-bench pose --json: $(head -c 400 bench.json)"
import json, sys
def no_nan(c):
    raise ValueError("non-JSON constant " + c)
r = json.loads(open(sys.argv[1]).read(), parse_constant=no_nan)
assert r["schema"] == 2 and r["mode"] == "pose", r
for row in r["rows"]:
    for k, v in row.items():
        assert k == "name" or v is None or isinstance(v, (int, float)), (k, v)
assert isinstance(r["rows"][0]["detected"], int), r["rows"][0]
assert any(v is None for row in r["rows"] for v in row.values()), "no null for the missing angles"
PY

# --help does no work: no files written
run "$bin/zynqtag-planes" --help --out helpdir scene.png
[ ! -e helpdir ] && [ ! -e scene-blur.png ] || fail "zynqtag-planes --help wrote files"

# usage errors are 2 with the option and its range, numbers as typed
run "$bin/zynqtag-planes" --sigma 5 scene.png
expect_rc 2 "zynqtag-planes --sigma 5"
grep -q -- "--sigma: expected a number in 0..2, got '5'" err.txt || fail "--sigma message: $err"
run "$bin/zynqtag-planes" --impl fast scene.png
expect_rc 2 "zynqtag-planes --impl fast"
grep -q -- "--impl: expected one of optimized, reference, got 'fast'" err.txt || fail "--impl message: $err"
run "$bin/zynqtag-detect" --threads 100 scene.png
expect_rc 2 "zynqtag-detect --threads 100"
grep -q -- "--threads: expected an integer in 1..64, got '100'" err.txt || fail "--threads message: $err"
grep -q "000000" err.txt && fail "raw doubles in a message: $err"
run "$bin/zynqtag-detect" --sigma 0.5x scene.png
expect_rc 2 "zynqtag-detect --sigma 0.5x"
run "$bin/zynqtag-detect" --family nosuch scene.png
expect_rc 2 "zynqtag-detect --family nosuch"
grep -q "nosuch" err.txt || fail "unknown family not named: $err"
run "$bin/zynqtag-detect" --list-families
expect_rc 0 "--list-families"
grep -qx tag36h11 out.txt || fail "--list-families: $out"

# unreadable inputs: one line each, naming the file and what is wrong; exit 1
echo "some notes" >notes.txt
head -c 300 scene.png >corrupt.png
run "$bin/zynqtag-detect" --json notes.txt corrupt.png missing.png scene.png
expect_rc 1 "zynqtag-detect with unreadable inputs"
[ "$(wc -l <err.txt)" -eq 3 ] || fail "expected 3 lines on stderr, got:\n$err"
grep -q "^zynqtag-detect: notes.txt: not a picture or a video" err.txt || fail "notes.txt: $err"
grep -q "^zynqtag-detect: corrupt.png: a corrupt or truncated PNG" err.txt || fail "corrupt.png: $err"
grep -q "^zynqtag-detect: missing.png: No such file" err.txt || fail "missing.png: $err"
[ "$(wc -l <out.txt)" -eq 1 ] || fail "expected 1 JSON line: $out"

# JSON: schema, backend as fields, numbers as numbers
run "$bin/zynqtag-detect" --json --backend cpu scene.png
expect_rc 0 "zynqtag-detect --json"
python3 - out.txt <<'PY' || fail "JSON layout"
import json, sys
r = json.loads(open(sys.argv[1]).read())
assert r["schema"] == 2, r
b = r["backend"]
assert b == {"kind": "cpu", "device": None, "reason": None}, b
assert all(isinstance(v, (int, float)) for v in r["timing_ms"].values()), r["timing_ms"]
d = r["detections"][0]
assert d["id"] == 5 and isinstance(d["margin"], float), d
PY

# zynqtag-track: the same JSON layout; a calibration for another size refused
run "$bin/zynqtag-track" -q --source scene.png --camera 554,554,319.5,239.5 --tag-size 0.1 \
	--backend cpu --max-frames 1 --json -
expect_rc 0 "zynqtag-track --json -"
python3 - out.txt <<'PY' || fail "zynqtag-track JSON layout: $(head -c 400 out.txt)"
import json, sys
def no_nan(c):
    raise ValueError("non-JSON constant " + c)
recs = [json.loads(l, parse_constant=no_nan) for l in open(sys.argv[1])]
assert recs and all(r["schema"] == 2 for r in recs), recs
assert recs[0]["backend"] == {"kind": "cpu", "device": None, "reason": None}, recs[0]["backend"]
assert recs[-1]["stats"]["backend"]["kind"] == "cpu", recs[-1]
PY
printf '%%YAML:1.0\n---\nimage_width: 1280\nimage_height: 720\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [1040, 0, 637, 0, 1030, 362, 0, 0, 1]\n' >cam720.yaml
run "$bin/zynqtag-track" --source scene.png --calib cam720.yaml --tag-size 0.1 --json -
expect_rc 1 "zynqtag-track with a 1280x720 calibration on 640x480 frames"
grep -q "640x480 frame, but the calibration (cam720.yaml) is for 1280x720" err.txt ||
	fail "track calibration size: $err"
[ -z "$out" ] || fail "zynqtag-track ran with the wrong calibration: $out"

# live inputs: a PGM stream on stdin, an image sequence, a GStreamer pipeline
"$bin/zynqtag-render" -o tag7.pgm --tag tag36h11,7,0.1,0,0,0.5 --margin 1 >/dev/null || fail "render tag7.pgm"
cat tag7.pgm tag7.pgm tag7.pgm | "$bin/zynqtag-detect" --json - >out.txt 2>err.txt
rc=$?
expect_rc 0 "zynqtag-detect - (PGM stream)"
python3 - out.txt <<'PY' || fail "stdin PGM stream: $(cat out.txt)"
import json, sys
recs = [json.loads(l) for l in open(sys.argv[1])]
assert [r["frame"] for r in recs] == [0, 1, 2], recs
assert all(r["image"] == "stdin" and [d["id"] for d in r["detections"]] == [7] for r in recs)
PY
head -c 1000 tag7.pgm | "$bin/zynqtag-detect" - >out.txt 2>err.txt
rc=$?
expect_rc 1 "zynqtag-detect - (truncated PGM)"
grep -q "stdin: frame 0: truncated" err.txt || fail "truncated PGM on stdin: $(cat err.txt)"
cp tag7.pgm seq_0001.pgm && cp tag7.pgm seq_0002.pgm
run "$bin/zynqtag-detect" --json 'seq_%04d.pgm'
expect_rc 0 "zynqtag-detect seq_%04d.pgm"
[ "$(grep -c '"id":7' out.txt)" -eq 2 ] || fail "image sequence: $out"
run "$bin/zynqtag-detect" --json --frames 2 \
	'videotestsrc num-buffers=5 ! videoconvert ! video/x-raw,format=GRAY8,width=320,height=240 ! appsink'
expect_rc 0 "zynqtag-detect GStreamer pipeline"
[ "$(grep -c '"width":320' out.txt)" -eq 2 ] || fail "GStreamer pipeline, --frames 2: $out"
run "$bin/zynqtag-detect" 'nosuchelement ! appsink'
expect_rc 1 "zynqtag-detect with a broken pipeline"
grep -q "the GStreamer pipeline does not start" err.txt || fail "broken pipeline: $err"
run "$bin/zynqtag-detect" /dev/video99
expect_rc 1 "zynqtag-detect /dev/video99"
grep -q "/dev/video99" err.txt || fail "missing camera: $err"

# zynqtag-planes: --gray-raw refuses a picture; --out is created
run "$bin/zynqtag-planes" --gray-raw 640x480 scene.png
expect_rc 1 "zynqtag-planes --gray-raw on a PNG"
grep -q "scene.png: is a PNG picture, not raw gray" err.txt || fail "--gray-raw on a PNG: $err"
head -c 1000 /dev/zero >short.raw
run "$bin/zynqtag-planes" --gray-raw 64x64 short.raw
expect_rc 1 "zynqtag-planes --gray-raw on a file of the wrong size"
grep -q "1000 bytes, but 64x64 gray is 4096" err.txt || fail "--gray-raw size: $err"
run "$bin/zynqtag-planes" --out new/sub scene.png
expect_rc 0 "zynqtag-planes --out new/sub"
[ -f new/sub/scene-blur.png ] || fail "--out new/sub: no new/sub/scene-blur.png"
grep -q "sigma 0.8 " out.txt || fail "sigma not printed as typed: $out"
run "$bin/zynqtag-planes" corrupt.png
expect_rc 1 "zynqtag-planes on a corrupt PNG"
[ "$err" = "zynqtag-planes: corrupt.png: a corrupt or truncated PNG file (cannot be decoded)" ] ||
	fail "zynqtag-planes corrupt.png: $err"

if [ "$fails" -ne 0 ]; then
	echo "$fails check(s) failed"
	exit 1
fi
echo "PASS: command-line conventions"
