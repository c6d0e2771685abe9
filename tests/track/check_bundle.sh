#!/usr/bin/env bash
# zynqtag-track --bundle FILE:NAME: one bundle of an apriltag_ros tags.yaml
# with two (the same parsing as zynqtag-detect's, tools/common/bundle_arg.hpp).
# The named bundle is posed from its tags and is the LANDING_TARGET
# (target_num 0), within 5 mm of the render's truth; the other name poses
# nothing of this scene; the file's standalone tag is posed at its size with
# no --tag-size; the file without a name, an unknown name and a missing file
# are refused with the reason; a configuration file's `bundle` key takes
# FILE:NAME too.
#   check_bundle.sh BUILD/bin WORK
set -u
bin=$1 work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $*"; }
cam=500,500,319.5,239.5,-0.05,0.01,0,0

cat >tags.yaml <<'Y'
# apriltag_ros tags.yaml: a standalone tag and two bundles
standalone_tags:
  [
    {id: 7, size: 0.1},
  ]
tag_bundles:
  [
    {
      name: 'other',
      layout:
        [
          {id: 4, size: 0.08, x: 0.0, y: 0.0, z: 0.0, qw: 1.0, qx: 0.0, qy: 0.0, qz: 0.0},
          {id: 5, size: 0.08, x: 0.12, y: 0.0, z: 0.0, qw: 1.0, qx: 0.0, qy: 0.0, qz: 0.0}
        ]
    },
    {
      name: 'pad',
      layout:
        [
          {id: 0, size: 0.08, x: -0.06, y: 0.0, z: 0.0, qw: 1.0, qx: 0.0, qy: 0.0, qz: 0.0},
          {id: 1, size: 0.08, x: 0.06, y: 0.0, z: 0.0, qw: 1.0, qx: 0.0, qy: 0.0, qz: 0.0}
        ]
    }
  ]
Y
# the pad's origin in the camera frame per frame (x, y, z; turned a degrees
# about the optical axis), and tag 7 beside it
poses=("0.02 -0.03 0.7 0" "-0.04 0.02 0.8 25")
for i in 0 1; do
	read -r x y z a <<<"${poses[$i]}"
	tags=$(awk -v x="$x" -v y="$y" -v z="$z" -v a="$a" 'BEGIN {
		r = a * 3.14159265358979 / 180; c = cos(r); s = sin(r)
		for (k = 0; k < 2; k++) { dx = k ? 0.06 : -0.06
			printf " --tag tag36h11,%d,0.08,%.6f,%.6f,%.6f,0,0,%s", k, x + c * dx, y + s * dx, z, a }
		printf " --tag tag36h11,7,0.1,%.6f,%.6f,%.6f,0,0,0", x, y + 0.13, z }')
	# shellcheck disable=SC2086
	"$bin/zynqtag-render" -o f$i.pgm --json f$i.json --camera $cam $tags --noise 1 >/dev/null || exit 1
done

track() { # out.jsonl args... -> status
	local out=$1
	shift
	"$bin/zynqtag-track" --source "f%d.pgm" --camera $cam --json "$out" --stats 0 -q "$@" 2>"${out%.jsonl}.err"
}
# frame i's bundle translation against the truth: the largest error, metres
bundle_err() {
	python3 - "$1" "${poses[0]}" "${poses[1]}" <<'P'
import json, sys
recs = [json.loads(l) for l in open(sys.argv[1]) if '"frame"' in l]
worst = 1.0 if len(recs) != 2 else 0.0
for r in recs:
    b = r.get("bundle", {}).get("pose")
    if not b or r["bundle"]["tags_used"] != 2:
        worst = 1.0
        continue
    truth = [float(v) for v in sys.argv[2 + r["frame"]].split()[:3]]
    worst = max(worst, max(abs(a - t) for a, t in zip(b["t"], truth)))
print(worst)
P
}

# the named bundle: posed from both tags, the landing target
if track pad.jsonl --bundle tags.yaml:pad; then ok; else bad "--bundle tags.yaml:pad: $(cat pad.err)"; fi
e=$(bundle_err pad.jsonl)
if awk -v e="$e" 'BEGIN { exit !(e < 0.005) }'; then ok; else bad "bundle pose off the truth by $e m"; fi
if [ "$(grep -c '"landing_target": {"time_usec": [0-9]*, "target_num": 0,' pad.jsonl)" = 2 ]; then ok; else
	bad "the bundle is not the landing target in both frames"
fi
# the standalone tag: posed at the file's size (0.1 m), no --tag-size given
z7=$(python3 -c '
import json, sys
for l in open("pad.jsonl"):
    if "\"frame\"" in l:
        d = [d for d in json.loads(l)["detections"] if d["id"] == 7]
        print(d[0]["pose"]["t"][2] if d and d[0]["pose"] else "none")' | head -n 1)
if awk -v z="$z7" 'BEGIN { exit !(z > 0.69 && z < 0.71) }'; then ok; else bad "standalone tag 7: z $z7 (truth 0.7)"; fi

# the other bundle: none of its tags in view
if track other.jsonl --bundle tags.yaml:other && [ "$(grep -c 'no tag of the bundle seen' other.jsonl)" = 2 ]; then ok; else
	bad "--bundle tags.yaml:other: $(cat other.err)"
fi

# refused: no name with two bundles, an unknown name (status 1, at start-up);
# a missing file (status 2, a usage error)
track noname.jsonl --bundle tags.yaml
rc=$?
if [ $rc = 1 ] && grep -q "tags.yaml: 2 bundles (other, pad): choose one with FILE:NAME" noname.err; then ok; else
	bad "no name: rc $rc: $(cat noname.err)"
fi
track nope.jsonl --bundle tags.yaml:nope
rc=$?
if [ $rc = 1 ] && grep -q "no bundle named 'nope' (other, pad)" nope.err; then ok; else bad "unknown name: rc $rc: $(cat nope.err)"; fi
track missing.jsonl --bundle missing.yaml:pad
rc=$?
if [ $rc = 2 ] && grep -q "missing.yaml': No such file or directory" missing.err; then ok; else
	bad "missing file: rc $rc: $(cat missing.err)"
fi

# the configuration file's key
printf 'bundle = "%s"\n' "$work/tags.yaml:pad" >bundle.toml
if track conf.jsonl --config bundle.toml && [ "$(bundle_err conf.jsonl)" = "$e" ]; then ok; else
	bad "bundle = \"tags.yaml:pad\" in a configuration file: $(cat conf.err)"
fi
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
