#!/bin/sh
# fetch_negatives.sh DIR: the negative set of the detector's false-accept
# tests and of `zynqtag-bench negatives`: real photos and textures with no
# AprilTag in them, taken from Debian packages (downloaded with apt-get
# download and unpacked with dpkg-deb, not installed; nothing is committed):
#   python3-skimage   skimage/data: photos (astronaut, camera, coffee, rocket, ...)
#                     and textures (brick, grass, gravel, ...), >= 8 kB
#   mate-backgrounds  nature photos and abstract wallpapers, < 3 MB
#   desktop-base      Debian's themes and boot screens, >= 40 kB
# Idempotent: DIR/.packages records the package versions; when they match, the
# set is already there.
set -eu

if [ $# -ne 1 ] || [ "$1" = "-h" ] || [ "$1" = "--help" ]; then
    echo "usage: $0 DIR   (fetches the negative image set into DIR)" >&2
    [ $# -eq 1 ] && exit 0
    exit 2
fi
dir=$1
pkgs="python3-skimage mate-backgrounds desktop-base"

versions=""
for p in $pkgs; do
    v=$(apt-cache show --no-all-versions "$p" 2>/dev/null | sed -n 's/^Version: //p' | head -n 1)
    if [ -z "$v" ]; then
        echo "$0: apt knows no package $p (run apt-get update?)" >&2
        exit 1
    fi
    versions="$versions$p $v
"
done
if [ -f "$dir/.packages" ] && [ "$(cat "$dir/.packages")" = "$(printf %s "$versions")" ]; then
    exit 0
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
# apt-get download drops to the _apt user unless told otherwise; the temporary
# folder is ours, so download as we are.
if ! apt-get -q -o APT::Sandbox::User="$(id -un)" download $pkgs >download.log 2>&1; then
    cat download.log >&2
    echo "$0: cannot download $pkgs" >&2
    exit 1
fi
for d in ./*.deb; do
    dpkg-deb -x "$d" root
done

mkdir -p "$dir"
rm -f "$dir"/*.png "$dir"/*.jpg
n=0
# name prefix, folder, find's size test
copy() {
    prefix=$1 folder=$2
    shift 2
    for f in $(find "root/$folder" -maxdepth 4 -type f \( -name '*.png' -o -name '*.jpg' \) "$@" | sort); do
        cp "$f" "$dir/$prefix-$(echo "${f#root/"$folder"/}" | tr / _)"
        n=$((n + 1))
    done
}
copy skimage usr/lib/python3/dist-packages/skimage/data -size +8k
copy mate usr/share/backgrounds/mate -size -3M
copy debian usr/share/desktop-base -size +40k
copy debian usr/share/plymouth/themes -size +40k
# Drop the PNGs' colour profiles (iCCP): several are malformed, and libpng
# would warn about them on every read.
python3 - "$dir" <<'PY'
import struct, sys, pathlib
for f in pathlib.Path(sys.argv[1]).glob("*.png"):
    b = f.read_bytes()
    out, i = [b[:8]], 8
    while i < len(b):
        n = struct.unpack(">I", b[i:i + 4])[0]
        if b[i + 4:i + 8] != b"iCCP":
            out.append(b[i:i + 12 + n])
        i += 12 + n
    f.write_bytes(b"".join(out))
PY
printf %s "$versions" >"$dir/.packages"
echo "negative set: $n images in $dir"
