#!/bin/sh
# usage: build_fuzz.sh CMAKE SOURCE_DIR FUZZ_BUILD_DIR CLANG CLANGXX [LAUNCHER]
# Configures and builds the clang fuzz build (-DZT_FUZZ=ON): the library
# instrumented for libFuzzer, ASan and UBSan, and the targets of tests/fuzz.
# -O1 as libFuzzer's documentation suggests (planes_optimized.cpp keeps -O3).
set -eu
cmake=$1 src=$2 dir=$3 cc=$4 cxx=$5 launcher=${6:-}
"$cmake" -S "$src" -B "$dir" -DZT_FUZZ=ON -DCMAKE_BUILD_TYPE=None -DCMAKE_C_FLAGS=-O1 \
  -DCMAKE_CXX_FLAGS=-O1 -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" \
  ${launcher:+-DCMAKE_C_COMPILER_LAUNCHER="$launcher" -DCMAKE_CXX_COMPILER_LAUNCHER="$launcher"} \
  -DZT_WERROR=OFF >"$dir.configure.log" 2>&1 || { cat "$dir.configure.log"; exit 1; }
"$cmake" --build "$dir" --target zt-fuzz -j "$(nproc)"
