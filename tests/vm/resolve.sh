#!/usr/bin/env bash
# Prints, for one kernel series, the pinned Debian packages the VM bench uses
# (from tests/vm/pins.txt, the one record of them), as shell assignments:
#   ZT_KVER=6.12.118+deb12-armmp     (uname -r of the image)
#   ZT_PKGVER=6.12.118-1~deb12u1     (Debian version of image, headers, kbuild)
#   ZT_SUITE=bookworm                (the suite they are pinned from)
#   ZT_IMAGE=linux-image-6.12.118+deb12-armmp
#   ZT_HEADERS=linux-headers-6.12.118+deb12-armmp
#   ZT_COMMON=linux-headers-6.12.118+deb12-common
#   ZT_KBUILD=linux-kbuild-6.12.118+deb12
# scripts/setup.sh (the amd64 linux-kbuild) and tests/vm/fetch.sh call it.
# Nothing is resolved against the mirror here: tests/vm/pin.sh does that, on
# purpose, and its result is committed.
#
#   tests/vm/resolve.sh 6.1|6.12
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
pins=${ZT_VM_PINS:-$here/pins.txt}
series=${1:?usage: resolve.sh 6.1|6.12}

field() { # role -> "package version suite" of kernel-$series
	awk -v g="kernel-$series" -v r="$1" '$1 == g && $2 == r { print $4, $5, $3 }' "$pins"
}
read -r image ver suite < <(field image) || true
read -r headers _ < <(field headers) || true
read -r common _ < <(field common) || true
read -r kbuild _ < <(field kbuild) || true
image=${image%%:*} headers=${headers%%:*} common=${common%%:*} kbuild=${kbuild%%:*}
if [ -z "${image:-}" ] || [ -z "${headers:-}" ] || [ -z "${common:-}" ] || [ -z "${kbuild:-}" ]; then
	echo "resolve.sh: $pins has no complete kernel-$series entry (tests/vm/pin.sh $series)" >&2
	exit 1
fi
cat <<EOT
ZT_KVER=${image#linux-image-}
ZT_PKGVER=$ver
ZT_SUITE=$suite
ZT_IMAGE=$image
ZT_HEADERS=$headers
ZT_COMMON=$common
ZT_KBUILD=$kbuild
EOT
