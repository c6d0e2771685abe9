#!/usr/bin/env python3
# usage: hot.py HOTFILE MAPSFILE [N]
# Where a profiled run spent its modelled core cycles, by function: the
# a9prof plugin's hot=FILE (executions of each translated block) placed with
# the guest's /proc/self/maps (zt-a9-frames --maps) and the ELF symbols
# (arm-linux-gnueabihf-nm). Core cycles only (tools/a9/model.py's CPI), no
# cache misses: for finding the loops to optimise.
import bisect
import os
import subprocess
import sys
from collections import defaultdict

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import model  # noqa: E402

hot, maps = sys.argv[1], sys.argv[2]
top = int(sys.argv[3]) if len(sys.argv) > 3 else 25
regions = []
for line in open(maps):
    p = line.split()
    if len(p) >= 6 and "x" in p[1]:
        lo, hi = (int(x, 16) for x in p[0].split("-"))
        regions.append((lo, hi, int(p[2], 16), p[5]))
syms = {}


def symbols(path):
    if path not in syms:
        out = subprocess.run(["arm-linux-gnueabihf-nm", "-C", "--defined-only", "-n", path],
                             capture_output=True, text=True).stdout
        lst = []
        for line in out.splitlines():
            p = line.split(None, 2)
            if len(p) == 3 and p[1] in "tTwW":
                lst.append((int(p[0], 16) & ~1, p[2]))
        syms[path] = lst
    return syms[path]


def name(addr):
    for lo, hi, off, path in regions:
        if lo <= addr < hi:
            lst = symbols(path)
            # text is mapped at file offset `off`; for these ELF files vaddr == offset
            rel = addr - lo + off
            i = bisect.bisect_right([a for a, _ in lst], rel) - 1
            return (os.path.basename(path), lst[i][1] if i >= 0 else "?")
    return ("?", "?")


cyc = defaultdict(float)
ins = defaultdict(int)
for line in open(hot):
    p = line.split()
    addr, n, execs = int(p[0], 16), int(p[1]), int(p[2])
    c = {k: int(v) for k, v in (x.split("=") for x in p[3:])}
    key = name(addr)
    cyc[key] += execs * model.core_cycles(c)
    ins[key] += execs * n
tot = sum(cyc.values())
for key in sorted(cyc, key=cyc.get, reverse=True)[:top]:
    print(f"{100 * cyc[key] / tot:5.1f} %  {model.ms(cyc[key]):8.2f} ms  {ins[key]:>10}  "
          f"{key[0]}: {key[1][:110]}")
