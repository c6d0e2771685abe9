#!/usr/bin/env python3
"""Cycle model of the zynqtag core's DATAFLOW pixel chain (design estimate).

Models the windowed processes of hls/zt_core.cpp as they are written: each
runs one loop iteration per clock (II=1) when its input FIFO has an element
(for iterations that read) and its output FIFO has room (for iterations that
write); outputs appear after a fixed pipeline latency. The reader is taken to
be ahead (its bursts are absorbed by the beat FIFO); the consumers after the
gradient (polar stage, packers, writers) are taken to keep up (they need 1, 1/8
and 1/4 beats per pixel of the 64-bit port). Their pipeline fill (the polar
stage's ~47 cycles, an estimate, the longest) and the DDR latencies are added
as a fixed tail by docs/hls.md, not modelled here: a pipeline stalls as a whole
when its output FIFO is full, so its latency adds to the fill, not to II=1.

  blur_vertical    (H + 3) x W      reads the first H lines, writes from line 3
  blur_horizontal  H x (W + 3)      reads the first W columns, writes from column 3
  gradient_window  (H + 1) x (W + 1)

usage: cycle_model.py WIDTH HEIGHT [FIFO_DEPTH] [STAGE_LATENCY]
       cycle_model.py --check ZT_CORE_CPP
  --check: the model against the source and the formula docs/hls.md uses. For
  each windowed process, the model's loop must run as many iterations as the
  `total` of that loop in hls/zt_core.cpp (its expression evaluated at several
  sizes) and as its LOOP_TRIPCOUNT says at 16x16, 2048x2048 and 640x480, read
  and write W x H values; the modelled cycles must lie between the formula
  3W + H(W+3) + (W+1) and that plus the pipeline latencies.
"""
import sys
from collections import deque


def iterations(kind, w, h):
    """(reads, writes) of each loop iteration of one process."""
    if kind == "vblur":
        for r in range(h + 3):
            for _ in range(w):
                yield r < h, r >= 3
    elif kind == "hblur":
        for _ in range(h):
            for c in range(w + 3):
                yield c < w, c >= 3
    else:  # gradient
        for r in range(h + 1):
            for c in range(w + 1):
                yield c < w and r < h, r >= 1 and c >= 1


def simulate(w, h, depth=16, latency=4):
    kinds = ("vblur", "hblur", "gradient")
    fifos = [deque() for _ in range(len(kinds) + 1)]  # ready times of elements
    its = [iterations(k, w, h) for k in kinds]
    cur = [next(i) for i in its]
    done = [False] * len(kinds)
    source_left, sunk, t = w * h, 0, 0
    while sunk < w * h:
        if fifos[-1] and fifos[-1][0] <= t:
            fifos[-1].popleft()
            sunk += 1
        for p in reversed(range(len(kinds))):
            if done[p]:
                continue
            rd, wr = cur[p]
            fin, fout = fifos[p], fifos[p + 1]
            if rd and not (fin and fin[0] <= t):
                continue
            if wr and len(fout) >= depth:
                continue
            if rd:
                fin.popleft()
            if wr:
                fout.append(t + latency)
            try:
                cur[p] = next(its[p])
            except StopIteration:
                done[p] = True
        if source_left and len(fifos[0]) < depth:
            fifos[0].append(t + 1)
            source_left -= 1
        t += 1
    return t


LOOPS = {"vblur": ("blur_vertical", "VBLUR"), "hblur": ("blur_horizontal", "HBLUR"),
         "gradient": ("gradient_window", "GRAD")}


def source_loops(path):
    """{kind: (total expression, (min, max, avg) tripcount)} from zt_core.cpp."""
    import re
    src = open(path).read()
    out = {}
    for kind, (func, label) in LOOPS.items():
        body = src[src.index("void " + func + "("):]
        body = body[:body.index("\n}\n")]
        total = re.search(r"const uint32_t total = ([^;]+);", body).group(1)
        trip = re.search(label + r":\s*for[^\n]*\n(?:#pragma HLS PIPELINE[^\n]*\n)?"
                         r"#pragma HLS LOOP_TRIPCOUNT min = (\d+) max = (\d+) avg = (\d+)",
                         body)
        out[kind] = (total, tuple(int(x) for x in trip.groups()))
    return out


def c_eval(expr, w, h):
    """Evaluates a total expression of zt_core.cpp (C arithmetic on the sizes)."""
    env = {"pixels": w * h, "width": w, "height": h, "kLag": 3}
    return eval(expr.replace("uint32_t{width}", "width"), {"__builtins__": {}}, env)


def check(path):
    loops = source_loops(path)
    bad = 0
    for w, h in ((16, 16), (23, 19), (97, 61), (640, 480)):
        for kind in LOOPS:
            its = list(iterations(kind, w, h))
            reads = sum(1 for r, _ in its if r)
            writes = sum(1 for _, wr in its if wr)
            want = c_eval(loops[kind][0], w, h)
            ok = len(its) == want and reads == w * h and writes == w * h
            bad += not ok
            print(f"{'ok  ' if ok else 'FAIL'} {w}x{h} {kind}: {len(its)} iterations "
                  f"(source: {loops[kind][0]} = {want}), {reads} reads, {writes} writes")
        latency = 4
        cycles = simulate(w, h, 16, latency)
        formula = 3 * w + h * (w + 3) + (w + 1)
        ok = formula <= cycles <= formula + 3 * (latency + 1)
        bad += not ok
        print(f"{'ok  ' if ok else 'FAIL'} {w}x{h}: {cycles} cycles modelled, formula {formula}")
    for kind, (total, trip) in loops.items():
        want = tuple(sum(1 for _ in iterations(kind, w, h))
                     for w, h in ((16, 16), (2048, 2048), (640, 480)))
        ok = trip == want
        bad += not ok
        print(f"{'ok  ' if ok else 'FAIL'} {LOOPS[kind][1]} LOOP_TRIPCOUNT {trip}, model {want}")
    print(f"cycle model check: {bad} failure(s)")
    return 1 if bad else 0


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--check":
        sys.exit(check(sys.argv[2]))
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    w, h = int(sys.argv[1]), int(sys.argv[2])
    depth = int(sys.argv[3]) if len(sys.argv) > 3 else 16
    latency = int(sys.argv[4]) if len(sys.argv) > 4 else 4
    cycles = simulate(w, h, depth, latency)
    formula = 3 * w + h * (w + 3) + (w + 1)
    print(f"{w}x{h}: {cycles} cycles modelled; 3W + H(W+3) + (W+1) = {formula}")


if __name__ == "__main__":
    main()
