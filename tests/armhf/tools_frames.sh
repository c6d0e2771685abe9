#!/usr/bin/env bash
# The frames of the armhf.zynqtag-*_same_as_host tests (tests/armhf/CMakeLists.txt):
#   OUT/scene.pgm          a rendered scene (tag36h11 and tag16h5, noise)
#   OUT/set/               the scene and two real JPEGs (zynqtag-bench real)
#   OUT/seq/%04d.pgm       the scene and a real photo as PGM (zynqtag-track)
#
#   tools_frames.sh OUT REAL_DIR ZYNQTAG_RENDER ZT_A9_PREPARE
set -euo pipefail
out=$1 real=$2 render=$3 prepare=$4
for f in apriltag_tag1_640_480.jpg apriltag_robots.jpg 2023_AprilTags_162_36_Straight.png \
	2024_SpeakerCenter_19in.jpg; do
	[ -r "$real/$f" ] || { echo "$real/$f missing (the real camera frames of ../shared/real)" >&2; exit 1; }
done
rm -rf "$out"
mkdir -p "$out/set" "$out/seq"
"$render" -o "$out/scene.pgm" --json /dev/null --tag tag36h11,3,0.1,0,0,0.5,10,-20,30 \
	--tag tag16h5,9,0.05,0.1,0.05,0.5,0,0,45 --margin 1 --noise 2
"$prepare" "$out" "$real/apriltag_tag1_640_480.jpg"
cp "$out/scene.pgm" "$real/apriltag_tag1_640_480.jpg" "$real/2024_SpeakerCenter_19in.jpg" "$out/set/"
cp "$out/scene.pgm" "$out/seq/0000.pgm"
cp "$out/apriltag_tag1_640_480.pgm" "$out/seq/0001.pgm"
