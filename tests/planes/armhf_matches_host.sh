#!/bin/sh
# usage: armhf_matches_host.sh HOST_SELFCHECK ARMHF_SELFCHECK [SYSROOT_LIBDIR]
# Runs the self-check natively and the armhf build under qemu-arm; both must pass
# and print the same checksums.
set -eu
host=$1 arm=$2
# the toolchain's and multiarch's libraries first, make armhf's sysroot last
libs=/usr/arm-linux-gnueabihf/lib:/usr/lib/arm-linux-gnueabihf${3:+:$3}
[ -x "$arm" ] || { echo "armhf self-check $arm is missing: run 'make armhf' first" >&2; exit 1; }
h=$("$host") || { echo "$h"; echo "host self-check failed" >&2; exit 1; }
a=$(qemu-arm -L /usr/arm-linux-gnueabihf -E LD_LIBRARY_PATH="$libs" "$arm") || { echo "$a"; echo "armhf self-check failed" >&2; exit 1; }
echo "host:  $h" | head -n 20
echo "armhf: $a" | head -n 20
[ "$h" = "$a" ] || { echo "armhf and host planes differ" >&2; exit 1; }
echo "armhf (NEON) planes equal the host's"
