#!/usr/bin/env python3
"""Runs one program of the host build and the same program of the armhf build
(`make armhf`) under qemu-arm (user mode) with the same arguments, and requires
the same results: the same exit status, the same standard output (JSON Lines
compared with the keys that measure time or memory left out, numbers kept as
the program printed them; any other line as it is), and the same files written,
byte for byte. With --close KEY,...=REL the numbers under those JSON keys may
differ by REL relative: the pose (sin, cos, atan2 of two C libraries, and
Eigen's vectorized sums on the host against scalar ones on the Cortex-A9's
double precision) is not the same to the last digit; everything else must be.

The armhf program runs with the armhf build's sysroot (Debian's armhf packages,
ZT_ARMHF_SYSROOT in its CMake cache) as qemu-arm's -L: its loader, C library,
OpenCV and their libraries, the build's own libraries first.

  same_as_host.py --host BIN --armhf-build DIR --qemu QEMU --out DIR
                  [--drop KEY,...] [--close KEY,...=REL] [--expect-files N]
                  [--expect-exit N] -- ARG...

In ARG, {out} stands for the folder where each side writes its files
(OUT/host, OUT/armhf); in its standard output that folder reads {out} again.
"""
import argparse
import filecmp
import json
import os
import re
import shutil
import subprocess
import sys


def cache_value(build, key):
    try:
        with open(os.path.join(build, "CMakeCache.txt")) as f:
            for line in f:
                m = re.match(r"^%s:[A-Z]+=(.*)$" % re.escape(key), line.rstrip("\n"))
                if m:
                    return m.group(1)
    except OSError:
        pass
    return ""


def strip_keys(v, drop):
    if isinstance(v, dict):
        return {k: strip_keys(x, drop) for k, x in v.items() if k not in drop}
    if isinstance(v, list):
        return [strip_keys(x, drop) for x in v]
    return v


def differences(h, a, close, rel, path="", inside=False):
    """Where two parsed JSON values differ (numbers as printed, except under close)."""
    if isinstance(h, dict) and isinstance(a, dict):
        if list(h) != list(a):
            return ["%s: keys %s vs %s" % (path, list(h), list(a))]
        return [d for k in h for d in differences(h[k], a[k], close, rel, path + "." + k,
                                                  inside or k in close)]
    if isinstance(h, list) and isinstance(a, list):
        if len(h) != len(a):
            return ["%s: %d vs %d elements" % (path, len(h), len(a))]
        return [d for i, (x, y) in enumerate(zip(h, a))
                for d in differences(x, y, close, rel, "%s[%d]" % (path, i), inside)]
    if h == a:
        return []
    if inside and isinstance(h, str) and isinstance(a, str):
        try:
            x, y = float(h), float(a)
            if abs(x - y) <= rel * max(abs(x), abs(y)) + 1e-15:
                return []
        except ValueError:
            pass
    return ["%s: host %s, armhf %s" % (path, h, a)]


def normalize(text, out, drop):
    """Lines of stdout: JSON objects without the dropped keys (numbers as printed)."""
    lines = []
    for line in text.replace(out, "{out}").splitlines():
        s = line.strip()
        if s.startswith("{") and s.endswith("}"):
            try:
                obj = json.loads(s, parse_float=str, parse_int=str)
            except ValueError:
                lines.append(line)
                continue
            if isinstance(obj, dict) and set(obj) <= drop:
                continue  # a line made only of what is dropped
            lines.append(strip_keys(obj, drop))
        else:
            lines.append(line)
    return lines


def run(cmd, env=None):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    return p.returncode, p.stdout.decode("utf-8", "replace"), p.stderr.decode("utf-8", "replace")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--host", required=True)
    ap.add_argument("--armhf-build", required=True)
    ap.add_argument("--qemu", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--drop", default="")
    ap.add_argument("--close", default="=0")
    ap.add_argument("--expect-files", type=int, default=0)
    ap.add_argument("--expect-exit", type=int, default=0)
    ap.add_argument("args", nargs="*")
    o = ap.parse_args()
    name = os.path.basename(o.host)
    arm = os.path.join(o.armhf_build, "bin", name)
    sysroot = cache_value(o.armhf_build, "ZT_ARMHF_SYSROOT")
    if not os.path.exists(arm):
        sys.exit("%s does not exist: run `make armhf` first (make test does)" % arm)
    if not sysroot or not os.path.isdir(sysroot):
        sys.exit("the armhf build has no sysroot (ZT_ARMHF_SYSROOT='%s'): `make armhf` makes it" % sysroot)
    if not o.qemu or not shutil.which(o.qemu):
        sys.exit("qemu-arm not found (Debian package qemu-user)")
    drop = set(k for k in o.drop.split(",") if k)
    keys, _, rel = o.close.partition("=")
    close, rel = set(k for k in keys.split(",") if k), float(rel or 0)

    res = {}
    for side in ("host", "armhf"):
        out = os.path.join(o.out, side)
        shutil.rmtree(out, ignore_errors=True)
        os.makedirs(out)
        args = [a.replace("{out}", out) for a in o.args]
        if side == "host":
            cmd = [o.host] + args
        else:
            lib = os.path.join(o.armhf_build, "lib")
            cmd = [o.qemu, "-L", sysroot, "-E", "LD_LIBRARY_PATH=" + lib, arm] + args
        rc, so, se = run(cmd)
        res[side] = (rc, normalize(so, out, drop), se, out)
        print("%s: exit %d, %d lines on stdout, %d files" % (side, rc, len(so.splitlines()), len(os.listdir(out))))

    (hrc, hout, herr, hdir), (arc, aout, aerr, adir) = res["host"], res["armhf"]
    bad = []
    if hrc != o.expect_exit:
        bad.append("the host program exited %d, expected %d: %s" % (hrc, o.expect_exit, herr.strip()[-2000:]))
    if arc != hrc:
        bad.append("exit status: host %d, armhf %d; armhf stderr: %s" % (hrc, arc, aerr.strip()[-2000:]))
    if len(hout) != len(aout):
        bad.append("stdout: host %d lines, armhf %d" % (len(hout), len(aout)))
    nclose = 0
    for i, (h, a) in enumerate(zip(hout, aout)):
        if h == a:
            continue
        d = differences(h, a, close, rel) if isinstance(h, dict) and isinstance(a, dict) else [
            "host %s, armhf %s" % (h, a)]
        if d:
            bad.append("stdout line %d differs: %s" % (i + 1, "; ".join(d[:5])))
        else:
            nclose += 1
    hf, af = sorted(os.listdir(hdir)), sorted(os.listdir(adir))
    if hf != af:
        bad.append("files differ: host %s, armhf %s" % (hf, af))
    else:
        _, mismatch, errors = filecmp.cmpfiles(hdir, adir, hf, shallow=False)
        for f in mismatch + errors:
            bad.append("%s differs between host and armhf" % f)
    if len(hf) < o.expect_files:
        bad.append("%d files written, expected %d" % (len(hf), o.expect_files))
    if bad:
        print("\n".join("FAIL: " + b for b in bad))
        return 1
    near = (" (%d of them identical but for %s within %g relative)" % (nclose, ",".join(sorted(close)), rel)
            if nclose else "")
    print("%s: armhf (qemu-arm) same as host: exit %d, %d lines of output identical%s, %d files "
          "byte for byte" % (name, hrc, len(hout), near, len(hf)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
