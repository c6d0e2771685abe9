#!/usr/bin/env python3
"""Derives zt_polar's constants (include/zynqtag/pixel.h) from their definitions
and checks the header against them.

  fit_polar_constants.py [pixel.h]   prints the derivation; exit 1 on a mismatch

The arctangent and the root are minimax polynomials on t in [0, tan(pi/8)],
found by Lawson's iteratively reweighted least squares on Chebyshev nodes (pure
Python, no numpy). Each is then scaled to the header's fixed-point formats and
rounded. The root's three constants are the rounded fit moved by at most one
unit each: the header takes the neighbour that minimises the exhaustive worst
magnitude error (0.725 LSB instead of 0.869 with plain rounding, as
test_pixel_math.cpp measures), because the truncating products bias it low.
"""
import math
import re
import sys


def solve(a, b):
    n = len(a)
    m = [row[:] + [v] for row, v in zip(a, b)]
    for i in range(n):
        p = max(range(i, n), key=lambda r: abs(m[r][i]))
        m[i], m[p] = m[p], m[i]
        for r in range(n):
            if r != i:
                f = m[r][i] / m[i][i]
                for c in range(i, n + 1):
                    m[r][c] -= f * m[i][c]
    return [m[i][n] / m[i][i] for i in range(n)]


def minimax(basis, f, xs, iterations=60):
    """Lawson: least squares whose weights grow where the error is large."""
    w = [1.0] * len(xs)
    for _ in range(iterations):
        a = [[sum(wk * bi(x) * bj(x) for x, wk in zip(xs, w)) for bj in basis] for bi in basis]
        b = [sum(wk * bi(x) * f(x) for x, wk in zip(xs, w)) for bi in basis]
        c = solve(a, b)
        err = [abs(sum(ci * bi(x) for ci, bi in zip(c, basis)) - f(x)) for x in xs]
        total = sum(wk * e for wk, e in zip(w, err))
        w = [wk * e / total for wk, e in zip(w, err)]
    return c, max(err)


def main():
    header = sys.argv[1] if len(sys.argv) > 1 else "include/zynqtag/pixel.h"
    text = open(header).read()
    have = {k: int(v) for k, v in re.findall(r"#define (ZT_\w+) (\d+)u", text)}

    tan8 = math.tan(math.pi / 8)
    nodes = 400
    ts = [tan8 * (1 - math.cos(math.pi * (k + 0.5) / nodes)) / 2 for k in range(nodes)]
    atan_c, atan_err = minimax([lambda t, k=k: t ** (2 * k + 1) for k in range(3)], math.atan, ts)
    us = [t * t for t in ts]
    root_c, root_err = minimax([lambda u, k=k: u ** k for k in range(3)],
                               lambda u: math.sqrt(1 + u), us)
    turn18 = 2 ** 18 / (2 * math.pi)  # radians to 2^-18 turn
    # Horner in u = t^2 held in Q0.17: each product by u multiplies by 2u.
    want = {
        "ZT_TAN_PI_8_Q16": math.ceil(tan8 * 65536),
        "ZT_RECIP_SEED_A": round(48 / 17 * 32768),
        "ZT_RECIP_SEED_B": round(32 / 17 * 32768),
        "ZT_ATAN_A1": round(atan_c[0] * turn18),
        "ZT_ATAN_A3": round(-atan_c[1] * turn18 / 2),
        "ZT_ATAN_A5": round(atan_c[2] * turn18 / 4),
        "ZT_HYPOT_H0": round(root_c[0] * 32768),
        "ZT_HYPOT_H1": round(root_c[1] * 32768 / 2),
        "ZT_HYPOT_H2": round(-root_c[2] * 32768 / 4),
        "ZT_INV_SQRT2_Q16": round(65536 / math.sqrt(2)),
    }
    tuned = {"ZT_HYPOT_H0", "ZT_HYPOT_H1", "ZT_HYPOT_H2"}
    print(f"atan fit {atan_c}, max error {atan_err:.2e} rad")
    print(f"sqrt(1+u) fit {root_c}, max error {root_err:.2e}")
    bad = 0
    for name, value in want.items():
        got = have.get(name)
        ok = got is not None and (abs(got - value) <= 1 if name in tuned else got == value)
        note = " (tuned by one unit)" if ok and got != value else ""
        print(f"  {name:18} derived {value:6}  pixel.h {got}{note}{'' if ok else '  MISMATCH'}")
        bad += not ok
    if atan_err > 4e-6 or root_err > 1e-5:
        print("fit error above the documented bound")
        bad += 1
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
