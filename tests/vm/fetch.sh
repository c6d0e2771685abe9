#!/usr/bin/env bash
# Downloads (apt-get download, exactly the versions pinned in tests/vm/pins.txt)
# and unpacks what the VM bench needs, cached under build/vm/ (gitignored):
#   build/vm/<series>/root/       image + headers (+ -common) unpacked
#   build/vm/<series>/env.sh      the resolve.sh assignments
#   build/vm/gst/root/            GStreamer's pinned packages (armhf), for the guest
#   build/vm/userland/root/       the guest userland: every "guest" pin (armhf)
#   build/vm/loopback/root/       v4l2loopback's DKMS source (the "loopback" pin),
#                                 built per kernel by make kernel
#   build/armhf-sysroot/          make armhf's sysroot: every "sysroot" pin (armhf),
#                                 OpenCV for the cross build and the qemu-arm runs
#                                 (ZT_ARMHF_SYSROOT names another folder)
# A second run with the same versions downloads nothing.
#
#   tests/vm/fetch.sh 6.1 6.12 [debug]   (debug: tests/vm/debug-kernel.sh)
#   tests/vm/fetch.sh sysroot            the armhf sysroot alone
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
out=${ZT_VM_DIR:-$top/build/vm}
debs=$out/debs
mkdir -p "$debs"

. "$here/apt-suite.sh"
export ZT_VM_DIR=$out
pins=${ZT_VM_PINS:-$here/pins.txt}
[ -s "$pins" ] || { echo "fetch: $pins missing (tests/vm/pin.sh writes it)" >&2; exit 1; }

# Versions and suites come from pins.txt only: nothing is resolved here.
# A pin is named suite/package:arch: the same package:arch may be pinned from
# two suites (the guest's Debian 13 libc6 and the sysroot's Debian 12 one).
declare -A VER
while read -r _ _ suite pkg ver; do
	VER[$suite/$pkg]=$ver
done < <(grep -v '^#' "$pins")
pins_of() { # group -> its pins, one suite/package:arch per line
	awk -v g="$1" '$1 == g { print $3 "/" $4 }' "$pins"
}
debpath() { # suite/pkg:arch -> DEB, the path of the cached .deb of the pinned version
	local p=${1#*/} ver=${VER[$1]:?$1 is not pinned in $pins}
	DEB=$debs/${p%%:*}_${ver//:/%3a}_${p#*:}.deb
}
debfile() { # suite/pkg:arch -> path of the cached .deb of the pinned version
	debpath "$1"
	echo "$DEB"
}
download() { # suite/pkg:arch ... -> into $debs unless the pinned .deb is there
	local id p name
	local -A want=()
	for id in "$@"; do
		[ -n "${VER[$id]:-}" ] || { echo "fetch: $id is not pinned in $pins" >&2; exit 1; }
		debpath "$id"
		[ -s "$DEB" ] && continue
		p=${id#*/} name=${p%%:*}
		case "${p#*:}" in all) ;; *) name=$p ;; esac
		want[${id%%/*}]+=" $name=${VER[$id]}"
	done
	for suite in "${!want[@]}"; do
		echo "fetch: apt-get download ($suite)${want[$suite]}"
		# shellcheck disable=SC2086 # the list is words
		if ! (cd "$debs" && zt_apt "$suite" apt-get download -q ${want[$suite]}); then
			echo "fetch: a pinned version is not on the mirror any more; tests/vm/pin.sh" \
				"resolves the current ones (review, run make vm-test, commit pins.txt)" >&2
			exit 1
		fi
	done
}
unpack() { # root pkg:arch...
	local root=$1 p
	shift
	mkdir -p "$root"
	for p in "$@"; do
		dpkg-deb -x "$(debfile "$p")" "$root"
	done
}

# --- the armhf sysroot: every "sysroot" pin unpacked into one root ---
# The packages are not installed: what their maintainer scripts would do that
# the programs need is done here (the links update-alternatives makes for
# libblas.so.3 and liblapack.so.3), and an empty etc/ld.so.cache keeps the
# loader under `qemu-arm -L` off the host's cache. Then every library that an
# ELF file of the root needs must be in the root.
sysroot() {
	local root=${ZT_ARMHF_SYSROOT:-$top/build/armhf-sysroot} stamp f lib d missing=0
	local multi=arm-linux-gnueabihf
	local -a sargs
	mapfile -t sargs < <(pins_of sysroot)
	[ ${#sargs[@]} -gt 0 ] || { echo "fetch: $pins has no sysroot pins (tests/vm/pin.sh sysroot)" >&2; exit 1; }
	download "${sargs[@]}"
	stamp=$(awk '$1 == "sysroot" { print $4, $5 }' "$pins" | sha1sum | cut -c1-12)
	if [ "$(cat "$root/.zt-stamp" 2>/dev/null)" = "$stamp" ]; then
		echo "fetch: sysroot ready: ${#sargs[@]} packages in $root"
		return
	fi
	rm -rf "$root"
	mkdir -p "$root/etc" "$root/usr/lib/$multi"
	# the libraries and headers only (no documentation, data, programs or static libraries)
	# shellcheck disable=SC2016 # $1 and $2 are the inner sh's
	for p in "${sargs[@]}"; do debpath "$p" && echo "$DEB"; done |
		xargs -P 2 -I{} sh -c 'dpkg-deb --fsys-tarfile "$1" | tar -x -C "$2" --exclude=./usr/share \
			--exclude=./usr/bin --exclude=./usr/sbin --exclude=./etc --exclude="*.a"' sh {} "$root"
	while read -r f lib; do
		for d in lib/$multi usr/lib/$multi lib usr/lib; do [ -e "$root/$d/$lib" ] && continue 2; done
		d=$(find "$root/usr/lib/$multi" -mindepth 2 -name "$lib" | head -n 1)
		if [ -n "$d" ]; then
			ln -s "${d#"$root/usr/lib/$multi/"}" "$root/usr/lib/$multi/$lib"
		else
			echo "fetch: sysroot: $lib (needed by ${f#"$root"}) is in no pinned package" >&2
			missing=1
		fi
	done < <(find "$root"/lib/$multi "$root"/usr/lib/$multi "$root"/lib "$root"/usr/lib -maxdepth 1 -name '*.so*' -type f -print0 | xargs -0 readelf -d 2>/dev/null |
		awk '/^File: / { f = $2 } /\(NEEDED\)/ { gsub(/[][]/, "", $5); if (!($5 in seen)) print f, $5; seen[$5] = 1 }')
	[ $missing = 0 ] || { echo "fetch: tests/vm/pin.sh sysroot resolves the closure again" >&2; exit 1; }
	: >"$root/etc/ld.so.cache"
	echo "$stamp" >"$root/.zt-stamp"
	echo "fetch: sysroot ready: ${#sargs[@]} packages unpacked into $root"
}

# `fetch.sh sysroot` alone needs none of the VM's packages
if [ "$*" = sysroot ]; then
	sysroot
	exit 0
fi

# --- userland (shared by both kernels): every "guest" pin ---
mapfile -t uargs < <(pins_of guest)
download "${uargs[@]}"
stamp=$(printf '%s\n' "${uargs[@]}" | while read -r p; do basename "$(debfile "$p")"; done | sha1sum | cut -c1-12)
if [ "$(cat "$out/userland/stamp" 2>/dev/null)" != "$stamp" ]; then
	rm -rf "$out/userland"
	unpack "$out/userland/root" "${uargs[@]}"
	echo "$stamp" >"$out/userland/stamp"
fi

# --- GStreamer for the guest (the v4l2convert pipeline): every "gst" pin ---
mapfile -t gargs < <(pins_of gst)
if [ ${#gargs[@]} -gt 0 ]; then
	download "${gargs[@]}"
	gstamp=$(printf '%s\n' "${gargs[@]}" | while read -r p; do basename "$(debfile "$p")"; done | sha1sum | cut -c1-12)
	if [ "$(cat "$out/gst/stamp" 2>/dev/null)" != "$gstamp" ]; then
		rm -rf "$out/gst"
		unpack "$out/gst/root" "${gargs[@]}"
		echo "$gstamp" >"$out/gst/stamp"
	fi
fi

# --- v4l2loopback's source (the guest's MJPEG camera; make kernel builds it) ---
mapfile -t largs < <(pins_of loopback)
if [ ${#largs[@]} -gt 0 ]; then
	download "${largs[@]}"
	lstamp=$(printf '%s\n' "${largs[@]}" | while read -r p; do basename "$(debfile "$p")"; done | sha1sum | cut -c1-12)
	if [ "$(cat "$out/loopback/stamp" 2>/dev/null)" != "$lstamp" ]; then
		rm -rf "$out/loopback"
		unpack "$out/loopback/root" "${largs[@]}"
		echo "$lstamp" >"$out/loopback/stamp"
	fi
fi

# --- kernels ---
for series in "$@"; do
	if [ "$series" = sysroot ]; then
		sysroot
		continue
	fi
	if [ "$series" = debug ]; then
		# built from Debian's linux-source, not downloaded
		"$here/debug-kernel.sh" || exit 1
		continue
	fi
	res=$("$here/resolve.sh" "$series") || exit 1
	eval "$res"
	have=$(dpkg-query -W -f='${Version}' "$ZT_KBUILD" 2>/dev/null || true)
	if [ "$have" != "$ZT_PKGVER" ]; then
		echo "fetch: $ZT_KBUILD $ZT_PKGVER (amd64) is not installed (have '${have:-none}'): run 'make setup' as root" >&2
		exit 1
	fi
	kpins=("$ZT_SUITE/$ZT_IMAGE:armhf" "$ZT_SUITE/$ZT_HEADERS:armhf" "$ZT_SUITE/$ZT_COMMON:all")
	download "${kpins[@]}"
	d=$out/$series
	if [ "$(cat "$d/stamp" 2>/dev/null)" != "$ZT_PKGVER" ]; then
		rm -rf "$d"
		unpack "$d/root" "${kpins[@]}"
		# The headers' scripts and tools are links into linux-kbuild; point them
		# at the host's amd64 linux-kbuild of exactly this version.
		kb=/usr/lib/$ZT_KBUILD
		src=$d/root/usr/src
		for t in "$src/$ZT_HEADERS" "$src/$ZT_COMMON"; do
			for l in scripts tools; do
				[ -L "$t/$l" ] && ln -sfn "$kb/$l" "$t/$l"
			done
		done
		# the flavour's Makefile includes the -common tree by absolute path
		sed -i "s|^include /usr/src/|include $src/|" "$src/$ZT_HEADERS/Makefile"
		echo "$res" >"$d/env.sh"
		echo "$ZT_PKGVER" >"$d/stamp"
	fi
	echo "fetch: $series ready: $ZT_KVER ($ZT_PKGVER) in $d"
done
