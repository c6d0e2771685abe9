"""What the Python module's tests share: the build's programs (ZT_BIN), the real
frames (ZT_REAL_DIR), a scratch folder (ZT_TEST_OUT), scenes rendered by
zynqtag-render, pictures decoded as the programs decode them, and main(): a
run with a skipped test exits 77, which ctest counts as skipped, not passed."""
import json
import os
import subprocess
import sys
import threading
import time
import unittest

import numpy as np

BIN = os.environ.get("ZT_BIN", "")
REAL_DIR = os.environ.get("ZT_REAL_DIR", "")
OUT = os.environ.get("ZT_TEST_OUT", "/tmp/zt-python-tests")


def program(name):
    path = os.path.join(BIN, name)
    if not os.access(path, os.X_OK):
        raise unittest.SkipTest("%s not built (ZT_BIN=%s)" % (name, BIN))
    return path


def out_dir(name):
    d = os.path.join(OUT, name)
    os.makedirs(d, exist_ok=True)
    return d


def run(*args):
    """Runs a program of the build; its standard output."""
    p = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        raise AssertionError("%s failed (%d): %s" % (" ".join(args), p.returncode, p.stderr))
    return p.stdout


def read_pgm(path):
    """A binary 8-bit PGM (P5) as a 2-D uint8 array."""
    with open(path, "rb") as f:
        data = f.read()
    fields, pos = [], 0
    while len(fields) < 4:  # magic, width, height, maxval; '#' comments between
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos)
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    pos += 1  # the one whitespace byte before the pixels
    if fields[0] != b"P5" or int(fields[3]) != 255:
        raise ValueError("%s: not an 8-bit binary PGM" % path)
    w, h = int(fields[1]), int(fields[2])
    return np.frombuffer(data, np.uint8, w * h, pos).reshape(h, w)


def read_picture(path):
    """A picture (PNG, JPEG...) decoded by OpenCV as zynqtag-detect and
    zynqtag-planes decode it (zt-test-to-pgm), as a 2-D uint8 array."""
    pgm = os.path.join(out_dir("pictures"), os.path.basename(path) + ".pgm")
    if not os.path.exists(pgm) or os.path.getmtime(pgm) < os.path.getmtime(path):
        run(program("zt-test-to-pgm"), path, pgm)
    return read_pgm(pgm)


def render(name, *args):
    """A scene of zynqtag-render: (image, ground truth dict)."""
    path = os.path.join(out_dir("scenes"), name + ".pgm")
    run(program("zynqtag-render"), "-o", path, *args)
    with open(path[:-4] + ".json") as f:
        return read_pgm(path), json.load(f)


def real_frame(name):
    path = os.path.join(REAL_DIR, name)
    if not os.path.exists(path):
        raise unittest.SkipTest("%s missing (the real frames, ZT_REAL_DIR=%s)" % (name, REAL_DIR))
    return path


def assert_runs_beside_python(test, fn):
    """fn() (a call into the library) lets another Python thread run: this
    thread counts while another calls fn three times; with the GIL held
    through the call it would stop for each whole call, so no count would fall
    in the middle one."""
    t0 = time.perf_counter()
    fn()
    once = time.perf_counter() - t0
    span = {}

    def work():
        span["start"] = time.perf_counter()
        for _ in range(3):
            fn()
        span["end"] = time.perf_counter()

    ticks = []
    th = threading.Thread(target=work)
    th.start()
    while th.is_alive():
        ticks.append(time.perf_counter())
    th.join()
    mid = (span["start"] + span["end"]) / 2
    near_mid = [t for t in ticks if abs(t - mid) < once / 3]
    test.assertTrue(near_mid, "no tick of this thread while the call ran (%d ticks in all, "
                    "one call %.1f ms)" % (len(ticks), once * 1e3))


def main():
    prog = unittest.main(exit=False, verbosity=2)
    r = prog.result
    if not r.wasSuccessful():
        sys.exit(1)
    if r.skipped:
        print("SKIPPED: %d of %d tests could not run here (see above)" % (len(r.skipped), r.testsRun))
        sys.exit(77)
    sys.exit(0)
