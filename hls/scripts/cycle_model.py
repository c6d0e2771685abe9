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


def main():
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
