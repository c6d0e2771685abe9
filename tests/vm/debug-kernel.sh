#!/usr/bin/env bash
# Builds the VM bench's debug kernel: Debian's linux-source (6.1, installed
# by scripts/setup.sh as /usr/src/linux-source-*.tar.xz) for armhf with
# KASAN, lockdep (PROVE_LOCKING), DEBUG_ATOMIC_SLEEP, DMA_API_DEBUG, debug
# objects and the media test drivers, from allnoconfig plus
# tests/vm/debug.config (only what QEMU's virt machine and the bench need:
# about 930 objects, an hour or more on a shared 2-core machine with KASAN's
# instrumentation, tests/vm/README.md). Cached under build/vm/debug/:
#   src/     the unpacked source (once per linux-source version)
#   obj/     the build tree (O=); also what zynqtag.ko builds against
#   root/    boot/vmlinuz-<kver>, lib/modules/<kver>/, usr/src/<headers> -> obj
#   env.sh   the same assignments as resolve.sh prints for Debian's kernels
# A second run with nothing changed builds nothing. Nice 10, -j2 by default
# (ZT_DEBUG_JOBS).
#
#   tests/vm/debug-kernel.sh          (make kernel KERNELS=debug calls it)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
out=${ZT_VM_DIR:-$top/build/vm}/debug
jobs=${ZT_DEBUG_JOBS:-2}
cross=${KERNEL_CROSS:-arm-linux-gnueabihf-}
frag=$here/debug.config
die() { echo "debug-kernel: $*" >&2; exit 1; }

tarball=$(ls /usr/src/linux-source-*.tar.xz 2>/dev/null | head -n 1)
[ -n "$tarball" ] || die "no /usr/src/linux-source-*.tar.xz (run make setup)"
srcpkg=$(basename "$tarball" .tar.xz)
srcver=$(dpkg-query -W -f='${Version}' "$srcpkg" 2>/dev/null || stat -c %Y "$tarball")
command -v "${cross}gcc" >/dev/null || die "${cross}gcc not found (run make setup)"

mkdir -p "$out"
src=$out/src obj=$out/obj root=$out/root
if [ "$(cat "$src/.zt-stamp" 2>/dev/null)" != "$srcver" ]; then
	echo "debug-kernel: unpacking $srcpkg $srcver"
	rm -rf "$src" "$obj" "$root"
	mkdir -p "$src"
	tar -xJf "$tarball" -C "$src" --strip-components=1
	echo "$srcver" >"$src/.zt-stamp"
fi

kmake() { nice -n 10 make -C "$src" O="$obj" ARCH=arm CROSS_COMPILE="$cross" "$@"; }
mkdir -p "$obj"
# configure when the fragment (or this script) changed
cfgstamp=$(cat "$frag" "$0" | sha1sum | cut -c1-12)
if [ "$(cat "$obj/.zt-config" 2>/dev/null)" != "$cfgstamp" ] || [ ! -s "$obj/.config" ]; then
	echo "debug-kernel: configuring (allnoconfig + $(basename "$frag"))"
	kmake -s KCONFIG_ALLCONFIG="$frag" allnoconfig
	# every line of the fragment must have survived Kconfig's dependencies
	miss=$(grep -E '^(CONFIG_|# CONFIG_)' "$frag" | while IFS= read -r l; do
		grep -qxF "$l" "$obj/.config" || echo "$l"
	done)
	[ -z "$miss" ] || die "options Kconfig dropped (unmet dependencies): $(echo $miss)"
	echo "$cfgstamp" >"$obj/.zt-config"
fi
kver=$(kmake -s kernelrelease)
t0=$(date +%s)
echo "debug-kernel: building $kver (-j$jobs, log: $obj/build.log)"
kmake -j"$jobs" zImage modules >"$obj/build.log" 2>&1 || { tail -n 40 "$obj/build.log"; die "build failed"; }
rm -rf "$root"
mkdir -p "$root/boot" "$root/usr/src"
cp "$obj/arch/arm/boot/zImage" "$root/boot/vmlinuz-$kver"
kmake -s INSTALL_MOD_PATH="$root" INSTALL_MOD_STRIP=1 DEPMOD=true modules_install >/dev/null
rm -f "$root/lib/modules/$kver/build" "$root/lib/modules/$kver/source"
ln -sfn "$obj" "$root/usr/src/linux-headers-$kver"
cat >"$out/env.sh" <<EOT
ZT_KVER=$kver
ZT_PKGVER=$srcver
ZT_IMAGE=$srcpkg
ZT_HEADERS=linux-headers-$kver
ZT_COMMON=
ZT_KBUILD=
EOT
echo "$srcver" >"$out/stamp"
echo "debug-kernel: $kver ready in $out ($(($(date +%s) - t0))s)"
