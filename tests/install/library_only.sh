#!/usr/bin/env bash
# libzynqtag alone: configured with the programs and tests off and OpenCV and
# GTest made unfindable (CMAKE_DISABLE_FIND_PACKAGE_*), it must configure,
# build, install, and link neither.
#   library_only.sh SOURCE_DIR WORK_DIR
set -euo pipefail
src=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
cmake -S "$src" -B "$work/build" -DCMAKE_BUILD_TYPE=Release -DZT_TOOLS=OFF -DBUILD_TESTING=OFF \
	-DCMAKE_DISABLE_FIND_PACKAGE_OpenCV=ON -DCMAKE_DISABLE_FIND_PACKAGE_GTest=ON \
	>"$work/configure.log" 2>&1 || { cat "$work/configure.log"; fail "configure without OpenCV and GTest"; }
cmake --build "$work/build" -j2 >"$work/build.log" 2>&1 || { tail -30 "$work/build.log"; fail "build"; }
cmake --install "$work/build" --prefix "$work/prefix" >"$work/install.log" || fail "install"
lib=$(find "$work/prefix" -name 'libzynqtag.so.*.*' | head -n1)
[ -n "$lib" ] || fail "no libzynqtag.so installed"
if readelf -d "$lib" | grep -E 'NEEDED.*(opencv|gtest)'; then
	fail "the library links OpenCV or GTest"
fi
[ ! -e "$work/prefix/bin/zynqtag-detect" ] || fail "programs installed with ZT_TOOLS=OFF"
echo "PASS: library-only build without OpenCV and GTest ($(basename "$lib"))"
