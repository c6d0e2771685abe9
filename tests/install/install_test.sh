#!/usr/bin/env bash
# Installs the build into a temporary prefix and builds the example (copied
# out of the tree) against it three ways: CMake package, CMake + pkg-config,
# and a bare compiler line from `pkg-config --cflags --libs`.
#   install_test.sh BUILD_DIR EXAMPLE_DIR
set -euo pipefail
build=$1
example=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix

cmake --install "$build" --prefix "$prefix" >"$tmp/install.log"
fail() { echo "FAIL: $*"; exit 1; }

for f in include/zynqtag/accel.hpp include/zynqtag/zynqtag.h include/zynqtag/dmabuf.hpp \
         include/zynqtag/image.hpp include/zynqtag/pixel.h include/linux/zynqtag.h; do
	[ -f "$prefix/$f" ] || fail "$f not installed"
done
lib=$(find "$prefix" -name 'libzynqtag.so.*.*' | head -n1)
[ -n "$lib" ] || fail "libzynqtag.so.X.Y not installed"
libdir=$(dirname "$lib")
soname=$(readelf -d "$lib" | sed -n 's/.*Library soname: \[\(.*\)\]/\1/p')
[ "$soname" = libzynqtag.so.0 ] || fail "SONAME is '$soname', expected libzynqtag.so.0"
[ -L "$libdir/libzynqtag.so.0" ] && [ -L "$libdir/libzynqtag.so" ] || fail "so symlinks missing"
pc=$(find "$prefix" -name zynqtag.pc | head -n1)
cfg=$(find "$prefix" -name zynqtagConfig.cmake | head -n1)
[ -n "$pc" ] && [ -n "$cfg" ] || fail "zynqtag.pc or zynqtagConfig.cmake not installed"
echo "installed: $lib (SONAME $soname), $pc, $cfg"

# the programs and their manual pages (from --help, by help2man)
for p in zynqtag-detect zynqtag-planes; do
	[ -x "$prefix/bin/$p" ] || fail "bin/$p not installed"
	man=$prefix/share/man/man1/$p.1
	[ -f "$man" ] || fail "share/man/man1/$p.1 not installed"
	grep -q '^\.TH' "$man" || fail "$p.1 is not a manual page"
	grep -q 'quiet' "$man" || fail "$p.1 does not list the options of --help"
	v=$(LD_LIBRARY_PATH=$(dirname "$lib") "$prefix/bin/$p" --version) || fail "installed $p does not run"
	echo "installed: bin/$p ($v), share/man/man1/$p.1"
done

cp -r "$example" "$tmp/src"
export LD_LIBRARY_PATH=$libdir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}

echo "--- find_package(zynqtag)"
cmake -S "$tmp/src" -B "$tmp/b1" -DCMAKE_PREFIX_PATH="$prefix" >"$tmp/b1.log" || { cat "$tmp/b1.log"; fail "configure (CMake package)"; }
grep 'zynqtag .* from' "$tmp/b1.log"
cmake --build "$tmp/b1" -j2 >/dev/null || fail "build (CMake package)"
"$tmp/b1/example_cpp"
"$tmp/b1/example_c"

echo "--- pkg-config in CMake"
export PKG_CONFIG_PATH=$(dirname "$pc")
cmake -S "$tmp/src" -B "$tmp/b2" -DEXAMPLE_USE_PKGCONFIG=ON >"$tmp/b2.log" || { cat "$tmp/b2.log"; fail "configure (pkg-config)"; }
grep 'zynqtag .* from pkg-config' "$tmp/b2.log"
cmake --build "$tmp/b2" -j2 >/dev/null || fail "build (pkg-config)"
"$tmp/b2/example_cpp"

echo "--- cc \$(pkg-config --cflags --libs zynqtag)"
# shellcheck disable=SC2046
cc -std=c99 -Wall -Werror -o "$tmp/example_c" "$tmp/src/example.c" $(pkg-config --cflags --libs zynqtag)
"$tmp/example_c"
echo "PASS: installed package usable by CMake and pkg-config"
