#!/bin/sh
# Lists the functions of include/zynqtag/pixel.h that the HLS core calls, from
# the compiler's own output: hls/zt_core.cpp built at -O0 (nothing inlined, so
# every function it calls is a local symbol of the object) against the
# stand-ins, intersected with the functions pixel.h defines (pixel.h compiled
# with -fkeep-inline-functions). One name per line on stdout.
#   pixel_calls.sh CXX CC ROOT WORKDIR
set -eu
cxx=$1 cc=$2 root=$3 work=$4
mkdir -p "$work"
"$cxx" -std=c++14 -O0 -fno-inline -w -c -I"$root/include" -I"$root/hls" \
    "$root/hls/zt_core.cpp" -o "$work/zt_core_O0.o"
printf '#include <zynqtag/pixel.h>\n' > "$work/pixel_all.c"
"$cc" -O0 -fkeep-inline-functions -w -c -I"$root/include" "$work/pixel_all.c" \
    -o "$work/pixel_all.o"
nm "$work/pixel_all.o" | awk '$2 ~ /^[tT]$/ { print $3 }' | sort -u > "$work/pixel_all.txt"
nm -C "$work/zt_core_O0.o" | awk '$2 ~ /^[tTwW]$/ { $1 = ""; $2 = ""; print }' |
    sed 's/^ *//; s/(.*//' | sort -u > "$work/core_functions.txt"
comm -12 "$work/pixel_all.txt" "$work/core_functions.txt"
