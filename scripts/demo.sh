#!/usr/bin/env bash
# make demo: the main job on the embedded default backend (the CPU) on a sample
# scene the project renders itself: the pixel front's planes as pictures with
# their statistics, then the tags found (when zynqtag-detect is built).
set -euo pipefail
build=${1:-build}
bin=$build/bin
out=$build/demo
mkdir -p "$out"

sample=$out/sample.png
echo "== rendering the sample scene: two tag36h11 tags, clutter, noise -> $sample"
"$bin/zynqtag-render" -o "$sample" --size 640x480 --fov 60 \
  --tag tag36h11,0,0.10,-0.06,0.00,0.50,20,-15,10 \
  --tag tag36h11,7,0.08,0.09,-0.03,0.60,-10,25,0 \
  --clutter 6 --noise 2 --seed 3

echo "== pixel front on the CPU backend (blurred, magnitude and theta planes)"
"$bin/zynqtag-planes" --out "$out" "$sample"

# The sample's camera: 640x480 with a 60 degree vertical field of view,
# fx = fy = 240 / tan(30 deg) = 415.69, centre (319.5, 239.5) in OpenCV's convention.
echo "== AprilTag detection and pose (tag 0 is 0.10 m, tag 7 is 0.08 m)"
"$bin/zynqtag-detect" --draw "$out" --camera 415.69,415.69,319.5,239.5 \
  --tag-size 0=0.10 --tag-size 7=0.08 "$sample"
echo "== ground truth rendered with the scene: $out/sample.json"
echo "== pictures are in $out/"
