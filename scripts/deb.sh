#!/usr/bin/env bash
# make deb: the Debian packages of debian/ (docs/packages.md), built by
# dpkg-buildpackage from a copy of the checkout's tracked files (so the
# checkout gets no debian/tmp or obj-* and a stale build/ is never packaged),
# then checked by lintian: any error or warning fails.
#   scripts/deb.sh OUT_DIR [ARCH...]   ARCH: amd64 (the host) and/or armhf
# Results: OUT_DIR/*.deb for the host, OUT_DIR/armhf/*.deb for armhf (the
# library alone: build profile pkg.zynqtag.libonly, debian/rules).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
out=$1
shift
archs=("${@:-$(dpkg --print-architecture)}")
host=$(dpkg --print-architecture)
version=$(dpkg-parsechangelog -l "$top/debian/changelog" -S Version)
jobs=${JOBS:-$(nproc)}
mkdir -p "$out"
out=$(cd "$out" && pwd)

failed=0
for arch in "${archs[@]}"; do
	dir=$out
	[ "$arch" = "$host" ] || dir=$out/$arch
	src=$dir/zynqtag-$version
	rm -rf "$src" "$dir"/*.deb "$dir"/*.buildinfo "$dir"/*.changes
	mkdir -p "$src"
	git -C "$top" ls-files -z --cached | (cd "$top" && tar --null -T - -cf -) | tar -C "$src" -xf -
	opts=(-us -uc -b "-j$jobs")
	if [ "$arch" != "$host" ]; then
		# -d: the cross build takes the project's toolchain file and the armhf
		# libraries the cross build of make armhf uses (libapriltag3:armhf,
		# libdrm2:armhf by multiarch), not the -dev packages of Build-Depends,
		# whose armhf builds cannot be co-installed with the amd64 ones.
		opts+=(-a "$arch" -Ppkg.zynqtag.libonly -d)
	fi
	echo "deb: dpkg-buildpackage ${opts[*]} ($arch, in $src)"
	if ! (cd "$src" && dpkg-buildpackage "${opts[@]}") >"$dir/build-$arch.log" 2>&1; then
		tail -n 40 "$dir/build-$arch.log"
		echo "deb: FAIL: $arch: dpkg-buildpackage (log: $dir/build-$arch.log)"
		failed=1
		continue
	fi
	rm -rf "$src"
	changes=$dir/zynqtag_${version}_$arch.changes
	# --fail-on error,warning: make deb's rule, zero of either
	if lintian --fail-on error,warning "$changes" >"$dir/lintian-$arch.log" 2>&1; then
		n=$(grep -c '^[EW]: ' "$dir/lintian-$arch.log" || true)
		echo "deb: PASS: $arch: $(cd "$dir" && ls ./*.deb | tr '\n' ' ')(lintian: $n errors or warnings)"
	else
		cat "$dir/lintian-$arch.log"
		echo "deb: FAIL: $arch: lintian (log: $dir/lintian-$arch.log)"
		failed=1
	fi
done
exit "$failed"
