#!/usr/bin/env bash
# Writes tests/vm/pins.txt: the exact Debian packages (name, architecture,
# version, suite) the VM bench uses, resolved against the mirror now. The bench
# itself never resolves anything: it reads pins.txt, downloads exactly those
# versions and prints them, so a mirror update changes no result without a
# commit. Run this on purpose (e.g. when fetch.sh reports that a pinned
# version has left the mirror), review the diff, run make vm-test, commit.
#
#   tests/vm/pin.sh            every group: the kernel series, the guest
#                              userland, GStreamer, v4l2loopback, the armhf sysroot
#   tests/vm/pin.sh sysroot    the armhf sysroot alone (the other lines kept)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
export ZT_VM_DIR=${ZT_VM_DIR:-$top/build/vm}
. "$here/apt-suite.sh"
SERIES=(6.1 6.12)
# The guest userland, with its run-time dependency closure: from Debian 13,
# whose v4l-utils (1.30) knows the fields kernels up to 6.12 fill in (Debian
# 12's 1.22 checks 6.8's max_num_buffers as reserved). busybox-static is the
# shell; libdrm2 serves the library's guest tests (vgem dumb buffers).
GUEST_SUITE=trixie
GUEST_PKGS=(busybox-static v4l-utils libdrm2)
# What the closure may leave out: only packaging machinery and libraries no
# guest binary loads (busybox is static; v4l-utils needs none of these).
GUEST_SKIP='^(debconf|perl-base|dpkg|tar|gcc-1[0-9]-base|libcrypt1|libselinux1|libpcre2.*|libcap2|libzstd1|liblzma5|libbz2-1.0|zlib1g|libmd0|libacl1|libaudit.*|libdb5.3|libpam.*|libsystemd0|liblz4-1|libgcrypt20|libgpg-error0|libdrm-common|libcap-ng0|usrmerge|usr-is-merged|base-files|mawk|debianutils|coreutils|init-system-helpers)$'

# GStreamer for the guest's v4l2convert pipeline: exactly the packages whose
# files the pipeline loads (gst-launch-1.0; the coreelements, videotestsrc
# and video4linux2 plugins; their libraries), found with readelf from those
# binaries, not the packages' whole dependency closure (plugins-good alone
# pulls in pulseaudio, soup, X11, ...). run.sh copies only those files.
GST_SUITE=trixie
GST_PKGS=(gstreamer1.0-tools libgstreamer1.0-0 gstreamer1.0-plugins-base
	libgstreamer-plugins-base1.0-0 gstreamer1.0-plugins-good libglib2.0-0t64
	liborc-0.4-0t64 libgudev-1.0-0 libatomic1 libpcre2-8-0 libffi8 libcap2)

# The VM's MJPEG camera (guest.d/mjpeg.sh): v4l2loopback, built by `make
# kernel` from Debian's DKMS source package (architecture all) against each
# kernel of the bench. Debian 13's: Debian 12's 0.12.7 builds for 6.1 only
# (it calls strlcpy, gone from 6.8 on); 0.15.0 builds for 6.1 and 6.12.
LOOPBACK_SUITE=trixie
LOOPBACK_PKGS=(v4l2loopback-dkms)

# The armhf sysroot of `make armhf` (docs/board.md, section 6): OpenCV's modules
# that zynqtag-detect, -planes and -bench link (their -dev packages for the
# headers), libapriltag and libdrm (what libzynqtag links) and the C and C++
# runtime, with exactly the libraries their ELF files load (DT_NEEDED, found
# with readelf in the unpacked packages, to closure), not the packages' whole
# dependency closure (libopencv-core406 alone pulls in Mesa and X through
# libglx0; imgcodecs' libgdal32 a database client, a PDF renderer, ...).
SYSROOT_SUITE=bookworm
SYSROOT_PKGS=(libopencv-core406 libopencv-imgproc406 libopencv-imgcodecs406 libopencv-videoio406
	libopencv-calib3d406 libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
	libopencv-videoio-dev libopencv-calib3d-dev libopencv-features2d-dev libopencv-flann-dev
	libapriltag3 libdrm2 libc6 libstdc++6 libgcc-s1)

policy_ver() { # suite pkg:arch -> candidate version
	zt_apt "$1" apt-cache policy "$2" | awk '$1 == "Candidate:" { print $2; exit }'
}

kernel_series() { # series -> pins lines
	local series=$1 meta
	case "$series" in
	6.1) meta=linux-image-armmp ;;
	6.12) meta=linux-image-6.12-armmp ;;
	*) echo "pin.sh: unknown kernel series '$series'" >&2; return 2 ;;
	esac
	dep_of() { # package:arch regex -> first matching dependency name
		apt-cache depends "$1" 2>/dev/null |
			sed -n 's/^ *|\{0,1\}Depends: <\{0,1\}\([^:>]*\).*/\1/p' | grep -E "$2" | head -n1
	}
	# the armmp meta-package names the image; the image's headers name their
	# -common package and their linux-kbuild, which must be the amd64 package
	# of exactly the headers' version (the headers' scripts link into it)
	local image kver headers common kbuild pkgver kbvers
	image=$(dep_of "$meta:armhf" '^linux-image-[0-9]')
	[ -n "$image" ] || { echo "pin.sh: cannot resolve $meta:armhf (apt-get update? armhf added?)" >&2; return 1; }
	kver=${image#linux-image-}
	headers=linux-headers-$kver
	common=$(dep_of "$headers:armhf" '^linux-headers-.*-common$')
	kbuild=$(dep_of "$headers:armhf" '^linux-kbuild-')
	pkgver=$(policy_ver bookworm "$headers:armhf")
	kbvers=$(apt-cache madison "$kbuild:amd64" 2>/dev/null | awk -F' *[|] *' '{ print $2 }')
	if [ -z "$common" ] || [ -z "$kbuild" ] || [ -z "$pkgver" ]; then
		echo "pin.sh: incomplete resolution for $series ($image)" >&2
		return 1
	fi
	if ! grep -qxF "$pkgver" <<<"$kbvers"; then
		echo "pin.sh: $kbuild has no version $pkgver for amd64 (has: $(echo $kbvers))" >&2
		return 1
	fi
	printf '%-12s %-8s %-9s %-44s %s\n' \
		"kernel-$series" image bookworm "$image:armhf" "$pkgver" \
		"kernel-$series" headers bookworm "$headers:armhf" "$pkgver" \
		"kernel-$series" common bookworm "$common:all" "$(policy_ver bookworm "$common")" \
		"kernel-$series" kbuild bookworm "$kbuild:amd64" "$pkgver"
}

guest() {
	local p
	zt_apt "$GUEST_SUITE" apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts \
		--no-breaks --no-replaces --no-enhances --no-pre-depends "${GUEST_PKGS[@]}" 2>/dev/null |
		sed -n 's/^\([a-z0-9][^ <>:]*\)\(:armhf\)\{0,1\}$/\1/p' | grep -Ev "$GUEST_SKIP" | sort -u |
		while read -r p; do
			printf '%-12s %-8s %-9s %-44s %s\n' guest lib "$GUEST_SUITE" "$p:armhf" "$(policy_ver "$GUEST_SUITE" "$p:armhf")"
		done
}

gst() {
	local p
	for p in "${GST_PKGS[@]}"; do
		printf '%-12s %-8s %-9s %-44s %s\n' gst lib "$GST_SUITE" "$p:armhf" "$(policy_ver "$GST_SUITE" "$p:armhf")"
	done
}

loopback() {
	local p
	for p in "${LOOPBACK_PKGS[@]}"; do
		printf '%-12s %-8s %-9s %-44s %s\n' loopback src "$LOOPBACK_SUITE" "$p:all" "$(policy_ver "$LOOPBACK_SUITE" "$p:all")"
	done
}

# The DT_NEEDED closure of SYSROOT_PKGS: download the packages (armhf, or all),
# unpack each alone, and add, from the direct Depends of the packages taken so
# far, those that ship a library some taken ELF file needs and no taken package
# ships; until none is missing. Debian's shlibs dependencies guarantee that the
# package shipping a needed library is among the needer's direct Depends.
sysroot() {
	local p f s c line
	w=$(mktemp -d) # (global: the EXIT trap removes it)
	trap 'rm -rf "$w"' EXIT
	mkdir -p "$w/debs" "$w/pkg"
	local -A taken=() tried=() deps=()
	armhf_apt() { zt_apt "$SYSROOT_SUITE" "$@" -o APT::Architecture=armhf; }
	fetch() { # names... -> $w/pkg/<name>/ (each unpacked alone) and its .prov/.need
		local want=() p f
		for p in "$@"; do [ -n "${tried[$p]:-}" ] || { tried[$p]=1; want+=("$p"); }; done
		[ ${#want[@]} -gt 0 ] || return 0
		# one by one only when the batch fails (a virtual name among them)
		(cd "$w/debs" && armhf_apt apt-get download -q "${want[@]}" >/dev/null 2>&1) ||
			for p in "${want[@]}"; do
				(cd "$w/debs" && armhf_apt apt-get download -q "$p" >/dev/null 2>&1) ||
					echo "pin.sh: sysroot: cannot download $p (virtual?), not followed" >&2
			done
		for p in "${want[@]}"; do
			f=$(compgen -G "$w/debs/${p}_*.deb" | head -n 1) || continue
			mkdir -p "$w/pkg/$p" && dpkg-deb -x "$f" "$w/pkg/$p"
			find "$w/pkg/$p" \( -type f -o -type l \) -name '*.so*' -printf '%f\n' | sort -u >"$w/pkg/$p.prov"
			find "$w/pkg/$p" -type f \( -name '*.so*' -o -perm -u+x \) -print0 |
				xargs -0 -r readelf -d 2>/dev/null | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' |
				sort -u >"$w/pkg/$p.need" || true # (readelf fails on the files that are no ELF)
		done
	}
	depends_of() { # names... -> deps[name]: the first alternative of each (Pre-)Depends
		armhf_apt apt-cache show --no-all-versions "$@" 2>/dev/null | awk '
			/^Package:/ { if (p != "") print p, d; p = $2; d = "" }
			/^(Pre-)?Depends:/ { sub(/^[^:]*: */, ""); n = split($0, a, / *, */)
				for (i = 1; i <= n; i++) { split(a[i], b, / *[|] */); x = b[1]
					sub(/[ :(].*/, "", x); d = d " " x } }
			END { if (p != "") print p, d }' >"$w/deps"
		while read -r p line; do deps[$p]=$line; done <"$w/deps"
	}
	fetch "${SYSROOT_PKGS[@]}"
	for p in "${SYSROOT_PKGS[@]}"; do taken[$p]=1; done
	depends_of "${SYSROOT_PKGS[@]}"
	while :; do
		local -a missing=() cand=() new=()
		mapfile -t missing < <(for p in "${!taken[@]}"; do cat "$w/pkg/$p.need"; done | sort -u |
			comm -23 - <(for p in "${!taken[@]}"; do cat "$w/pkg/$p.prov"; done | sort -u))
		[ ${#missing[@]} -gt 0 ] || break
		# shellcheck disable=SC2086 # deps[] holds words
		mapfile -t cand < <(for p in "${!taken[@]}"; do printf '%s\n' ${deps[$p]:-}; done | sort -u |
			while read -r c; do [ -n "${taken[$c]:-}" ] || echo "$c"; done)
		fetch "${cand[@]}"
		for c in "${cand[@]}"; do
			[ -s "$w/pkg/$c.prov" ] || continue
			if grep -qxFf <(printf '%s\n' "${missing[@]}") "$w/pkg/$c.prov"; then
				taken[$c]=1
				new+=("$c")
			fi
		done
		if [ ${#new[@]} -eq 0 ]; then
			echo "pin.sh: sysroot: no dependency ships ${missing[*]}" >&2
			return 1
		fi
		depends_of "${new[@]}"
	done
	for p in $(printf '%s\n' "${!taken[@]}" | sort); do
		f=$(compgen -G "$w/debs/${p}_*.deb" | head -n 1)
		case "$p" in *-dev) s=dev ;; *) s=lib ;; esac
		printf '%-12s %-8s %-9s %-44s %s\n' sysroot "$s" "$SYSROOT_SUITE" \
			"$p:$(dpkg-deb -f "$f" Architecture)" "$(dpkg-deb -f "$f" Version)"
	done
}

groups=${1:-all}
case "$groups" in
all | sysroot) ;;
*) echo "usage: tests/vm/pin.sh [sysroot]" >&2; exit 2 ;;
esac
out=$here/pins.txt
what="every group"
[ "$groups" = all ] || what="group $groups; the others as pinned before"
{
	echo "# The exact Debian packages the VM bench and the armhf sysroot use; written by"
	echo "# tests/vm/pin.sh ($(date -u +%Y-%m-%d) from $(zt_mirror): $what),"
	echo "# read by resolve.sh, fetch.sh, run.sh and scripts/setup.sh. Change it only by"
	echo "# running pin.sh and committing."
	printf '# %-10s %-8s %-9s %-44s %s\n' group role suite package:arch version
	if [ "$groups" = all ]; then
		for s in "${SERIES[@]}"; do kernel_series "$s"; done
		guest
		gst
		loopback
	else
		grep -v '^#' "$out" | awk '$1 != "sysroot"'
	fi
	sysroot
} >"$out.tmp"
if grep -qE ' (\(none\))?$' "$out.tmp"; then
	echo "pin.sh: some package has no candidate:" >&2
	grep -E ' (\(none\))?$' "$out.tmp" >&2
	exit 1
fi
mv "$out.tmp" "$out"
echo "pin.sh: wrote $out ($(grep -vc '^#' "$out") packages)"
