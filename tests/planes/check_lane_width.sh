#!/bin/sh
# usage: check_lane_width.sh x86|neon CXX SOURCE [compiler flags]
# pixel.h keeps every value in 16 bits so that SIMD lanes are 16 bits wide. A
# vectorizer that cannot prove an operand's type narrow widens the arithmetic to
# 32-bit lanes instead: the loop still vectorizes, at half the width. This
# fails if the compiled SOURCE contains any 32-bit lane arithmetic or 16 -> 32
# bit widening. x86-64: in the AVX2 and AVX-512 target_clones variants; the
# baseline SSE2 variant, for CPUs older than Haswell, may widen (GCC builds a
# high-half product by a constant from 32-bit shifts there), which is only
# slower. NEON: all of SOURCE; the high-half multiply's own vmull/vmovn pair is
# expected and allowed.
set -eu
arch=$1 cxx=$2 src=$3
shift 3
asm=$("$cxx" -std=c++17 -O3 "$@" -S -o - "$src") || {
  echo "check_lane_width: compiling $src failed" >&2; exit 1; }
case $arch in
  x86)
    # keep the bodies of the AVX2 and AVX-512 clones only
    asm=$(echo "$asm" | awk '/^[_A-Za-z][^[:space:]]*:$/ { keep = ($0 ~ /\.(avx2|arch_x86_64_v4):$/) } keep')
    [ -n "$asm" ] || { echo "check_lane_width: no AVX2/AVX-512 clones in $src" >&2; exit 1; }
    wide='v?pmulld|v?pmuludq|v?pmuldq|vpmullq|v?pmovzxwd|v?pmovsxwd|v?paddd|v?psubd|v?psrad|v?psrld|v?pslld' ;;
  neon) wide='vadd\.i32|vsub\.i32|vmul\.i32|vmla\.i32|vmovl\.[us]16|vshl\.i32|vabs\.s32' ;;
  *) echo "check_lane_width: unknown arch $arch" >&2; exit 2 ;;
esac
found=$(echo "$asm" | grep -oE "^[[:space:]]+($wide)[[:space:]]" | sort | uniq -c || true)
if [ -n "$found" ]; then
  echo "$found"
  echo "check_lane_width: $src has 32-bit lane arithmetic ($arch)" >&2
  exit 1
fi
echo "check_lane_width: $src computes in 16-bit lanes only ($arch: $(echo "$asm" | grep -cE '^[[:space:]]+v') vector instructions)"
