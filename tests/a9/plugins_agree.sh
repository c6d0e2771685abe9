#!/bin/sh
# usage: plugins_agree.sh PLUGIN_DIR ARMHF_PROGRAM
# The a9prof plugin against QEMU's own example plugins, built from the same
# Debian source package (tools/a9/qemu-plugins.sh): the instruction count must
# equal insn.c's, and the cache misses of both levels must agree with
# cache.c's two-level LRU model of the same Cortex-A9 geometry. Every
# instruction must also fall into one of a9prof's classes.
set -eu
dir=$1 prog=$2
for p in libinsn libcache liba9prof; do
    [ -f "$dir/$p.so" ] || { echo "$dir/$p.so is missing: run 'make a9-plugins' first" >&2; exit 1; }
done
sysroot=/usr/arm-linux-gnueabihf
run() { qemu-arm -L $sysroot -E LD_LIBRARY_PATH=$sysroot/lib "$@"; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run -plugin "$dir/libinsn.so" -d plugin -D "$tmp/insn.log" "$prog" > "$tmp/out1"
run -plugin "$dir/libcache.so,dcachesize=32768,dassoc=4,dblksize=32,icachesize=32768,iassoc=4,iblksize=32,l2=on,l2cachesize=524288,l2assoc=8,l2blksize=32,evict=lru" \
    -d plugin -D "$tmp/cache.log" "$prog" > "$tmp/out2"
run -plugin "$dir/liba9prof.so,out=$tmp/a9.prof${A9PROF_OPTS:-}" "$prog" > "$tmp/out3"
cmp -s "$tmp/out1" "$tmp/out3" || { echo "the program's output differs between runs" >&2; exit 1; }
python3 - "$tmp" <<'PY'
import sys
d = sys.argv[1]
insn = int(next(l for l in open(f"{d}/insn.log") if l.startswith("total insns")).split(":")[1])
lines = open(f"{d}/cache.log").read().splitlines()
hdr = next(i for i, l in enumerate(lines) if l.startswith("core #"))
v = lines[hdr + 1].split()
qc = {"dmiss": int(v[2]), "imiss": int(v[5]), "l2miss": int(v[8])}
prof = open(f"{d}/a9.prof").read().splitlines()
names = [x for x in prof[0].split()[1:] if "=" not in x]
last = [l for l in prof if l.startswith("C ")][-1].split()[2:]
c = dict(zip(names, map(int, last)))
mine = {"dmiss": c["l1d_rd_miss"] + c["l1d_wr_miss"], "imiss": c["l1i_miss"], "l2miss": c["l2_miss"]}
print(f"instructions: insn.c {insn}, a9prof {c['insns']}")
ok = insn == c["insns"]
for k, tol in (("dmiss", 0.005), ("l2miss", 0.005), ("imiss", 0.02)):
    err = abs(mine[k] - qc[k]) / max(qc[k], 1)
    print(f"{k}: cache.c {qc[k]}, a9prof {mine[k]} ({100 * err:.2f} %, allowed {100 * tol:.0f} %)")
    ok &= err <= tol
classes = {k: c[k] for k in ("neon_ls", "neon_q_alu", "vfp_div64", "load", "store", "branch")}
print("classes:", classes, "unknown:", c["unknown"])
ok &= all(classes.values()) and c["unknown"] == 0
sys.exit(0 if ok else 1)
PY
