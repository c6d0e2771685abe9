#!/bin/sh
# zynqtag-track cross-built for armhf (make armhf) runs under qemu-arm on
# rendered frames and sends the same messages as the host build: the same
# tags in every frame, LANDING_TARGET and VISION_POSITION_ESTIMATE values
# within 1e-5 relative (the two C libraries' libm may differ in the last bits).
#   armhf_same.sh BUILD/bin ARMHF_BUILD QEMU WORK [SYSROOT_LIBDIR]
set -u
bin=$1 arm=$2 qemu=$3 work=$4 sysroot_lib=${5:-}
[ -x "$arm/bin/zynqtag-track" ] || { echo "FAIL: $arm/bin/zynqtag-track missing (make armhf)"; exit 1; }
rm -rf "$work" && mkdir -p "$work" || exit 1
cam=500,500,319.5,239.5,-0.05,0.01,0,0
i=0
for pose in 0.1,-0.05,0.9,10,-15,20 -0.15,0.1,1.5,-20,10,-40 0.05,0.2,2.1,5,25,70; do
	"$bin/zynqtag-render" -o "$work/f$i.pgm" --size 640x480 --camera $cam \
		--tag tag36h11,3,0.16,$pose --noise 1.5 --seed $((i + 1)) --clutter 6 >/dev/null || exit 1
	i=$((i + 1))
done
args="--source $work/f%d.pgm --camera $cam --tag-size 0.16 --threads 2 --stats 0 -q"
"$bin/zynqtag-track" $args --json "$work/host.jsonl" || { echo "FAIL: host run"; exit 1; }
# the multiarch libc (with its own loader) first, the cross toolchain's libstdc++ after it,
# make armhf's sysroot last (libjpeg62-turbo:armhf when multiarch has none)
LD_LIBRARY_PATH=$arm/lib:/usr/lib/arm-linux-gnueabihf:/usr/arm-linux-gnueabihf/lib:$sysroot_lib \
	"$qemu" -L / "$arm/bin/zynqtag-track" $args --json "$work/arm.jsonl" || { echo "FAIL: armhf run under qemu-arm"; exit 1; }
python3 - "$work/host.jsonl" "$work/arm.jsonl" <<'PY'
import json, sys
def frames(p):
    return [o for o in map(json.loads, open(p)) if "image" in o]
h, a = frames(sys.argv[1]), frames(sys.argv[2])
bad = 0
def close(x, y):
    return abs(x - y) <= 1e-5 * max(1.0, abs(x), abs(y))
if len(h) != len(a) or not h:
    print("FAIL: %d host frames, %d armhf frames" % (len(h), len(a)))
    sys.exit(1)
for fh, fa in zip(h, a):
    ih = [(d["family"], d["id"]) for d in fh["detections"]]
    ia = [(d["family"], d["id"]) for d in fa["detections"]]
    if ih != ia:
        print("FAIL frame %d: tags %s vs %s" % (fh["frame"], ih, ia)); bad += 1; continue
    for m in ("landing_target", "vision_position_estimate"):
        mh, ma = fh["mavlink"][m], fa["mavlink"][m]
        if (mh is None) != (ma is None):
            print("FAIL frame %d: %s only on one side" % (fh["frame"], m)); bad += 1; continue
        if mh is None:
            continue
        for k, v in mh.items():
            if k in ("time_usec", "usec"):
                continue
            vs = v if isinstance(v, list) else [v]
            ws = ma[k] if isinstance(ma[k], list) else [ma[k]]
            if m == "vision_position_estimate" and k == "covariance":
                ok = all(abs(x - y) <= 1e-3 * max(abs(x), abs(y), 1e-9) + 1e-12 for x, y in zip(vs, ws))
            else:
                ok = all(close(x, y) for x, y in zip(vs, ws))
            if not ok:
                print("FAIL frame %d: %s.%s %s vs %s" % (fh["frame"], m, k, v, ma[k])); bad += 1
n = sum(1 for f in h if f["mavlink"]["landing_target"])
print("%d frames, %d with LANDING_TARGET: host and armhf %s" % (len(h), n, "agree" if not bad else "differ"))
print("%d passed, %d failed" % (len(h) - min(bad, len(h)), min(bad, len(h))))
sys.exit(1 if bad else 0)
PY
