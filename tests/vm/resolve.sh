#!/usr/bin/env bash
# Resolves, at run time, which Debian armhf kernel packages the bench uses for
# one kernel series, and the matching amd64 linux-kbuild. The one place that
# knows how the names are built; scripts/setup.sh and tests/vm/fetch.sh call it.
#
#   tests/vm/resolve.sh 6.1|6.12
# prints shell assignments:
#   ZT_KVER=6.12.118+deb12-armmp     (uname -r of the image)
#   ZT_PKGVER=6.12.118-1~deb12u1     (Debian version of image, headers, kbuild)
#   ZT_IMAGE=linux-image-6.12.118+deb12-armmp
#   ZT_HEADERS=linux-headers-6.12.118+deb12-armmp
#   ZT_COMMON=linux-headers-6.12.118+deb12-common
#   ZT_KBUILD=linux-kbuild-6.12.118+deb12
#
# The armmp meta-package names the image (linux-image-armmp for 6.1,
# linux-image-6.12-armmp for 6.12); the headers package of that image names
# its -common package and its linux-kbuild; the kbuild must be the amd64
# package of exactly the headers' version, because the headers' scripts and
# tools links point into it (several linux-kbuild-6.12.*+deb12 exist).
set -euo pipefail

series=${1:?usage: resolve.sh 6.1|6.12}
case "$series" in
6.1) meta=linux-image-armmp ;;
6.12) meta=linux-image-6.12-armmp ;;
*) echo "resolve.sh: unknown kernel series '$series'" >&2; exit 2 ;;
esac

dep_of() { # package:arch regex -> first matching dependency name
	apt-cache depends "$1" 2>/dev/null |
		sed -n 's/^ *|\{0,1\}Depends: <\{0,1\}\([^:>]*\).*/\1/p' | grep -E "$2" | head -n1
}

image=$(dep_of "$meta:armhf" '^linux-image-[0-9]')
if [ -z "$image" ]; then
	echo "resolve.sh: cannot resolve $meta:armhf (apt-get update? armhf architecture added?)" >&2
	exit 1
fi
kver=${image#linux-image-}
headers=linux-headers-$kver
common=$(dep_of "$headers:armhf" '^linux-headers-.*-common$')
kbuild=$(dep_of "$headers:armhf" '^linux-kbuild-')
# one apt-cache call for both: the headers' candidate and kbuild's versions
pol=$(apt-cache policy "$headers:armhf" "$kbuild:amd64")
pkgver=$(awk -v h="$headers:armhf:" '$0 == h { on = 1; next } /^[^ ]/ { on = 0 }
	on && $1 == "Candidate:" { print $2; exit }' <<<"$pol")
kbvers=$(awk -v h="$kbuild:amd64:" -v h2="$kbuild:" '$0 == h || $0 == h2 { on = 1; next } /^[^ ]/ { on = 0 }
	on && /^ +(\*\*\* )?[0-9]/ { print ($1 == "***") ? $2 : $1 }' <<<"$pol")
if [ -z "$common" ] || [ -z "$kbuild" ] || [ -z "$pkgver" ]; then
	echo "resolve.sh: incomplete resolution for $series ($image)" >&2
	exit 1
fi
# linux-kbuild-6.1 is one package name for many versions: insist on the same one.
if ! grep -qxF "$pkgver" <<<"$kbvers"; then
	echo "resolve.sh: $kbuild has no version $pkgver for amd64 (has: $(echo $kbvers))" >&2
	exit 1
fi
cat <<EOT
ZT_KVER=$kver
ZT_PKGVER=$pkgver
ZT_IMAGE=$image
ZT_HEADERS=$headers
ZT_COMMON=$common
ZT_KBUILD=$kbuild
EOT
