#!/bin/sh
# usage: tools/a9/qemu-plugins.sh OUTDIR
# Builds the QEMU TCG plugins of the A9 cost model into OUTDIR (cached: a
# second run with the same qemu-user does nothing):
#   libinsn.so, libhowvec.so, libcache.so  QEMU's own (tests/plugin/insn.c,
#       contrib/plugins/howvec.c, contrib/plugins/cache.c), from the Debian
#       source package of exactly the installed qemu-user; used to cross-check
#   liba9prof.so  zynqtag's (tools/a9/a9prof.c): instruction classes for
#       arm32/NEON, the A9's two cache levels, per-stage snapshots
# qemu-plugin.h, the plugin API, comes from the same source package. The
# deb-src line is scripts/setup.sh's (/etc/apt/sources.list.d/zynqtag-src.sources).
set -eu
out=${1:?usage: qemu-plugins.sh OUTDIR}
here=$(cd "$(dirname "$0")" && pwd)
ver=$(dpkg-query -W -f='${source:Version}' qemu-user 2>/dev/null) ||
    { echo "qemu-plugins: qemu-user is not installed (run scripts/setup.sh)" >&2; exit 1; }
stamp="$out/.stamp"
want="$ver $(md5sum "$here/a9prof.c" "$here/a9mark.h" "$0" | md5sum | cut -c1-32)"
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
    exit 0
fi
mkdir -p "$out/src"
src="$out/src"
if [ ! -f "$src/qemu-$ver.ok" ]; then
    echo "qemu-plugins: fetching Debian's qemu $ver source (apt-get source)"
    rm -rf "$src/pkg" && mkdir -p "$src/pkg"
    (cd "$src/pkg" && apt-get source -q --download-only "qemu=$ver" > fetch.log 2>&1) || {
        cat "$src/pkg/fetch.log" >&2
        echo "qemu-plugins: apt-get source qemu=$ver failed: is the deb-src line there (scripts/setup.sh)?" >&2
        exit 1
    }
    # unpack with Debian's patches applied, keep only the plugin API and examples
    (cd "$src/pkg" && dpkg-source -q -x ./*.dsc tree > unpack.log 2>&1) || {
        cat "$src/pkg/unpack.log" >&2; exit 1; }
    rm -rf "$src/include" "$src/plugins"
    mkdir -p "$src/include" "$src/plugins"
    cp "$src/pkg/tree/include/qemu/qemu-plugin.h" "$src/include/"
    cp "$src/pkg/tree/tests/plugin/insn.c" "$src/pkg/tree/contrib/plugins/howvec.c" \
       "$src/pkg/tree/contrib/plugins/cache.c" "$src/pkg/tree/COPYING" "$src/plugins/"
    rm -rf "$src/pkg"
    : > "$src/qemu-$ver.ok"
fi
cc=${CC:-cc}
glib=$(pkg-config --cflags --libs glib-2.0) ||
    { echo "qemu-plugins: glib's headers are missing (libglib2.0-dev, scripts/setup.sh)" >&2; exit 1; }
for p in insn howvec cache; do
    # shellcheck disable=SC2086
    $cc -O2 -fPIC -shared -Wall -I"$src/include" -o "$out/lib$p.so" "$src/plugins/$p.c" $glib
done
$cc -O2 -fPIC -shared -Wall -Wextra -Werror -I"$src/include" -I"$here" -o "$out/liba9prof.so" \
    "$here/a9prof.c" -lpthread
echo "$want" > "$stamp"
echo "qemu-plugins: built $out/{libinsn,libhowvec,libcache,liba9prof}.so against qemu $ver"
