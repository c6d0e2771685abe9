#!/usr/bin/env bash
# Downloads (apt-get download, versions resolved at run time) and unpacks what
# the VM bench needs, cached under build/vm/ (gitignored):
#   build/vm/<series>/root/       image + headers (+ -common) unpacked
#   build/vm/<series>/env.sh      the resolve.sh assignments
#   build/vm/userland/root/       busybox-static, v4l-utils and their libraries (armhf)
# A second run with the same versions downloads nothing.
#
#   tests/vm/fetch.sh 6.1 6.12
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
out=${ZT_VM_DIR:-$top/build/vm}
debs=$out/debs
mkdir -p "$debs"

# Packages are named pkg:armhf, or plain pkg for an architecture-independent
# one. Candidate versions are looked up once per run, all in one apt-cache
# call (apt-cache is slow on a loaded machine).
declare -A VER
arch_of() { case "$1" in *:*) echo "${1#*:}" ;; *) echo all ;; esac; }
lookup() { # pkg[:arch]... -> VER[pkg[:arch]]
	local p cur=
	local -a q=()
	for p in "$@"; do [ -n "${VER[$p]:-}" ] || q+=("$p"); done
	[ ${#q[@]} -gt 0 ] || return 0
	local line
	while IFS= read -r line; do
		case "$line" in
		[a-z0-9]*:) cur=${line%:} ;;
		*"Candidate: "*) [ -n "$cur" ] && VER[$cur]=${line##*Candidate: } ;;
		esac
	done < <(apt-cache policy "${q[@]}")
	for p in "${q[@]}"; do
		case "${VER[$p]:-(none)}" in
		"(none)") echo "fetch: no candidate for $p" >&2; exit 1 ;;
		esac
	done
}
debfile() { # pkg[:arch] -> path of the cached .deb of the candidate version
	local name=${1%%:*} arch ver
	arch=$(arch_of "$1")
	ver=${VER[$1]}
	echo "$debs/${name}_${ver//:/%3a}_${arch}.deb"
}
download() { # pkg[:arch] ... -> into $debs unless a .deb of that name/version is there
	local want=() p
	lookup "$@"
	for p in "$@"; do
		[ -s "$(debfile "$p")" ] || want+=("${p}=${VER[$p]}")
	done
	if [ ${#want[@]} -gt 0 ]; then
		echo "fetch: apt-get download ${want[*]}"
		# -o APT::Sandbox::User=root: the cache dir is root's, not _apt's
		(cd "$debs" && apt-get download -q -o APT::Sandbox::User=root "${want[@]}")
	fi
}
unpack() { # root pkg:arch...
	local root=$1 p
	shift
	mkdir -p "$root"
	for p in "$@"; do
		dpkg-deb -x "$(debfile "$p")" "$root"
	done
}

# --- userland (shared by both kernels) ---
# v4l-utils' run-time libraries, resolved from the package's dependencies;
# libdrm2 for the library's guest tests (vgem dumb buffers).
userland_pkgs() {
	apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts \
		--no-breaks --no-replaces --no-enhances --no-pre-depends \
		v4l-utils:armhf libdrm2:armhf 2>/dev/null |
		sed -n 's/^\([a-z0-9][^ <>]*\):armhf$/\1/p' |
		grep -Ev '^(debconf|perl-base|dpkg|tar|gcc-12-base|libcrypt1|libselinux1|libpcre2.*|libcap2|libzstd1|liblzma5|libbz2-1.0|zlib1g|libmd0|libacl1|libaudit.*|libdb5.3|libpam.*|libsystemd0|liblz4-1|libgcrypt20|libgpg-error0|libdrm-common)$' |
		sort -u
}
mapfile -t upk < <(userland_pkgs)
upk+=(busybox-static)
uargs=()
for p in "${upk[@]}"; do uargs+=("$p:armhf"); done
download "${uargs[@]}"
stamp=$(printf '%s\n' "${uargs[@]}" | while read -r p; do basename "$(debfile "$p")"; done | sha1sum | cut -c1-12)
if [ "$(cat "$out/userland/stamp" 2>/dev/null)" != "$stamp" ]; then
	rm -rf "$out/userland"
	unpack "$out/userland/root" "${uargs[@]}"
	echo "$stamp" >"$out/userland/stamp"
fi

# --- kernels ---
for series in "$@"; do
	res=$("$here/resolve.sh" "$series") || exit 1
	eval "$res"
	have=$(dpkg-query -W -f='${Version}' "$ZT_KBUILD" 2>/dev/null || true)
	if [ "$have" != "$ZT_PKGVER" ]; then
		echo "fetch: $ZT_KBUILD $ZT_PKGVER (amd64) is not installed (have '${have:-none}'): run 'make setup' as root" >&2
		exit 1
	fi
	download "$ZT_IMAGE:armhf" "$ZT_HEADERS:armhf" "$ZT_COMMON"
	d=$out/$series
	if [ "$(cat "$d/stamp" 2>/dev/null)" != "$ZT_PKGVER" ]; then
		rm -rf "$d"
		unpack "$d/root" "$ZT_IMAGE:armhf" "$ZT_HEADERS:armhf" "$ZT_COMMON"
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
