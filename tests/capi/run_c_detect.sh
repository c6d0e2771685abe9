#!/bin/sh
# Renders a scene with two tag36h11 tags (ids 3 and 7, 0.16 m and 0.08 m, on one
# plane, so they also form a bundle), then runs test_c_detect with the truth.
#   run_c_detect.sh zynqtag-render test_c_detect WORK
set -e
render=$1 test=$2 work=$3
mkdir -p "$work"
cam=500,500,319.5,239.5
"$render" -o "$work/scene.pgm" --json "$work/scene.json" --size 640x480 --camera $cam \
	--tag tag36h11,3,0.16,-0.12,0.02,1.1 --tag tag36h11,7,0.08,0.13,0.02,1.1 \
	--noise 1 >/dev/null
# the bundle in tag 3's frame: tag 7 sits 0.25 m along its x
printf '# two tags on one board\ntag36h11 3 0.16 0 0 0\ntag36h11 7 0.08 0.25 0 0\n' >"$work/bundle.txt"
args=$(python3 -c '
import json, sys
t = json.load(open(sys.argv[1]))["tags"]
print(" ".join("%d %g %.6f %.6f %.6f %.6f %.6f" % (g["id"], g["size"], g["center"][0], g["center"][1], *g["pose"]["t"]) for g in t))
' "$work/scene.json")
# shellcheck disable=SC2086
exec "$test" "$work/scene.pgm" "$work/bundle.txt" $cam $args
