#!/usr/bin/env bash
# The library alone (-DBUILD_TESTING=OFF -DZT_TOOLS=OFF) configures and builds
# with OpenCV and GoogleTest made unfindable (CMAKE_DISABLE_FIND_PACKAGE_*), so
# a find_package of either on the library's path fails this step. The build
# dir is kept (incremental, ccache) and is RelWithDebInfo: the ABI check
# (abi_check.sh) reads the types from its DWARF.
#   lib_only_build.sh SOURCE_DIR BUILD_DIR [JOBS]
set -euo pipefail
src=$1 build=$2 jobs=${3:-2}
# ccache's base_dir would make the DWARF's paths relative, and abidw could no
# longer tell the public headers' types from the others.
export CCACHE_BASEDIR=
mkdir -p "$build"
cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBUILD_TESTING=OFF -DZT_TOOLS=OFF \
	-DZT_PYTHON=OFF -DCMAKE_DISABLE_FIND_PACKAGE_OpenCV=ON -DCMAKE_DISABLE_FIND_PACKAGE_GTest=ON \
	>"$build.configure.log" 2>&1 || { cat "$build.configure.log"; echo "lib-only: FAIL: configure" >&2; exit 1; }
cmake --build "$build" -j "$jobs" --target zynqtag >"$build.build.log" 2>&1 ||
	{ tail -n 30 "$build.build.log"; echo "lib-only: FAIL: build" >&2; exit 1; }
lib=$(find "$build/lib" -maxdepth 1 -name 'libzynqtag.so.*.*' | head -n1)
echo "lib-only: PASS: $lib built without OpenCV or GoogleTest"
