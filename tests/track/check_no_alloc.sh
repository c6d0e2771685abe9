#!/usr/bin/env bash
# zynqtag-track's frame path makes no heap allocation once running: two runs
# over image sequences that differ only in length (the same four frames over
# and over: a landing pad of tag36h11 and tagStandard41h12 tags seen from two
# places, a lone tag that is not on the pad, nothing) count every malloc of
# the process (count_malloc_preload.so, LD_PRELOAD) and must count the same.
# With a bundle, per-family sizes, JSON Lines and a MAVLink link, so poses,
# bundle failures, the JSON and MAVLink formatting and the statistics are on
# the path.
#   check_no_alloc.sh BUILD/bin PRELOAD.so WORK
set -u
bin=$1 preload=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $*"; }
cam=500,500,319.5,239.5,-0.05,0.01,0,0

cat >pad.txt <<'B'
# the pad: four tags on one plane
tag36h11 0 0.08 -0.06 -0.06 0
tag36h11 1 0.08 0.06 -0.06 0
tagStandard41h12 2 0.08 -0.06 0.06 0
tagStandard41h12 3 0.04 0.06 0.06 0
B
# the pad's tags in the camera frame for the pad at (x, y, z) turned by a
# degrees about the optical axis: --tag options for zynqtag-render
pad_tags() {
	awk -v x="$1" -v y="$2" -v z="$3" -v a="$4" '!/^#/ {
		r = a * 3.14159265358979 / 180; c = cos(r); s = sin(r)
		printf " --tag %s,%s,%s,%.6f,%.6f,%.6f,0,0,%s", $1, $2, $3, x + c * $4 - s * $5, y + s * $4 + c * $5, z + $6, a
	}' pad.txt
}
# shellcheck disable=SC2046
"$bin/zynqtag-render" -o f0.pgm --camera $cam $(pad_tags 0 0 0.6 0) --noise 1 >/dev/null &&
	"$bin/zynqtag-render" -o f1.pgm --camera $cam $(pad_tags 0.03 -0.02 0.7 20) --noise 1 >/dev/null &&
	"$bin/zynqtag-render" -o f2.pgm --camera $cam --tag tag36h11,7,0.1,0.02,0.01,0.8,10,-5,0 \
		--noise 1 >/dev/null &&
	"$bin/zynqtag-render" -o f3.pgm --camera $cam --noise 1 >/dev/null || exit 1

# run N: N frames cycling f0..f3; prints the process's allocation count
run() {
	local n=$1 i
	rm -rf "seq$n" && mkdir "seq$n"
	for ((i = 0; i < n; i++)); do ln -s "../f$((i % 4)).pgm" "seq$n/$(printf %04d "$i").pgm"; done
	ZT_ALLOC_COUNT_FILE=$work/count$n LD_PRELOAD=$preload "$bin/zynqtag-track" --source "seq$n/%04d.pgm" \
		--camera $cam --family tag36h11 --family tagStandard41h12 --tag-size 0.08 \
		--tag-size tagStandard41h12:3=0.04 --bundle pad.txt --backend cpu --threads 2 \
		--mavlink udp:127.0.0.1:9 --json "track$n.jsonl" --stats 0 -q 2>"err$n.txt" || {
		echo "zynqtag-track failed: $(cat "err$n.txt")" >&2
		return 1
	}
	cat "$work/count$n"
}
short=$(run 8) && long=$(run 40) || exit 1
frames=$(grep -c '"frame"' track40.jsonl)
bundles=$(grep -c '"bundle": {"tags_used": 4, "pose": {' track40.jsonl)
if [ "$frames" = 40 ] && [ "$bundles" = 20 ]; then ok; else
	bad "expected 40 frames, 20 with the whole pad: $frames frames, $bundles with the pad"
fi
grep -q 'no tag of the bundle seen' track40.jsonl && ok || bad "no frame without the pad"
echo "allocations: $short in a run of 8 frames, $long in a run of 40 frames:" \
	"$(awk -v a="$short" -v b="$long" 'BEGIN { printf "%.2f", (b - a) / 32 }') per frame"
if [ "$short" = "$long" ]; then ok; else bad "the frame path allocates"; fi
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
