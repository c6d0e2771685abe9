#!/usr/bin/env python3
# The Cortex-A9 cost model (docs/a9-model.md): runs zt-a9-frames (armhf)
# under qemu-arm with the a9prof plugin, turns its counts into time at 667 MHz
# with the costs below, and writes build/a9/report.json and a table.
#
#   model.py run --build B --armhf BA --set small|full [--calibration FILE]
#   model.py calibrate --build B      (7-Zip's benchmark through the same model)
import argparse
import glob
import json
import os
import re
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

SYSROOT = "/usr/arm-linux-gnueabihf"
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

# ----------------------------------------------------------------- the costs
# Cycles per instruction class at the core (docs/a9-model.md gives the
# sources): the A9 decodes and issues at most two instructions a cycle, has
# two integer ALUs (one with the multiplier), one load/store unit and one
# NEON/VFP issue port shared with the load/store unit (GCC's
# config/arm/cortex-a9.md and cortex-a9-neon.md, contributed by ARM).
CPI = {
    "alu": 0.5,          # dual issue: two ALU pipelines
    "it": 0.5,
    "mul": 2.0,          # MAC pipeline: 32x32 multiply issues every 2 cycles
    "load": 1.0,         # one load/store unit; hits: latency hidden by OoO issue
    "store": 1.0,
    "ldm": 1.0,          # + ldm_regs below
    "stm": 1.0,
    "branch": 1.0,       # + mispredictions below
    "other": 2.0,
    "vfp_alu": 1.0,      # VFP add/compare/convert: pipelined, 1 a cycle
    "vfp_mul": 2.0,      # VMUL.F64 / VMLA: 2 issue cycles (VFPv3 in the MPE)
    "vfp_div32": 15.0,   # VDIV/VSQRT.F32, not pipelined
    "vfp_div64": 25.0,   # VDIV/VSQRT.F64, not pipelined
    "vfp_ls": 1.0,       # + vfp_ls_regs below
    "neon_d_alu": 1.0,   # neon_int_*: 1 issue cycle
    "neon_q_alu": 1.5,   # Q: 1 cycle basic, 2 for shifts/narrowing (shift_3, vqshl_qqq)
    "neon_d_mul": 1.0,   # mul_ddd_8_16: 1 cycle; ddd_32 2
    "neon_q_mul": 2.0,   # mul_qqq_8_16_32: 2 cycles (mla_qqq_32: 4)
    "neon_d_perm": 1.0,
    "neon_q_perm": 2.0,
    "neon_ls": 1.0,      # + neon_ls_regs below (64 bits a cycle)
    "to_core": 6.0,      # NEON/VFP -> ARM register (VMOV r, d[x], VMRS): waits for the NEON pipe
    "from_core": 1.0,
    "unknown": 1.0,
}
PER_REG = {"ldm_regs": 0.5, "stm_regs": 0.5, "vfp_ls_regs": 0.5, "neon_ls_regs": 0.5}
BRANCH_MISS_RATE = 0.05     # assumed: the model cannot see the predictor
BRANCH_MISS_CYCLES = 8      # A9: 8-stage pipeline refill (TRM: branch mispredict penalty)

MHZ = 667.0
NS = MHZ / 1000.0           # cycles per ns
L2_HIT = 8.0                # L1 miss served by the PL310 L2 (Zynq TRM: ~8 cycles)
L2_HIT_STORE = 2.0          # store misses drain through the store buffer
DDR_NS = 100.0              # L2 miss to DDR3, random access
DDR_STREAM_NS = 32.0        # L2 miss continuing an ascending stream: L2 prefetch, bandwidth bound (~1 GB/s read)
DDR_STORE_FACTOR = 0.5      # write-allocate fills behind buffered stores
NC_READ_NS = 100.0          # one load from uncached/write-combined memory: a DDR round trip, not overlapped
INVALIDATE_CYCLES_PER_LINE = 20.0  # dma_sync_*_for_cpu: L1 + PL310 invalidate by line
SYSCALL_US = 2.0            # futex wake/wait etc.: kernel entry, exit, scheduling
FPGA_MS = 3.11              # the HLS core: 311,400 cycles at 100 MHz for 640x480 (docs/hls.md)


def core_cycles(c):
    cyc = sum(c.get(k, 0) * v for k, v in CPI.items())
    cyc += sum(c.get(k, 0) * v for k, v in PER_REG.items())
    cyc += c.get("branch", 0) * BRANCH_MISS_RATE * BRANCH_MISS_CYCLES
    return cyc


def mem_cycles(c, dma="cached", mhz=MHZ):
    """Cycles lost to the memory system. dma: how device-written memory is
    read: 'cached' (cold lines, as the cache simulation saw them) or
    'uncached' (every access is a bus transaction; its cache misses removed)."""
    l1_rd = c.get("l1d_rd_miss", 0)
    l1_wr = c.get("l1d_wr_miss", 0)
    l2m = c.get("l2_miss", 0)
    l2seq = c.get("l2_miss_seq", 0)
    l2wr = c.get("l2_wr_miss", 0)
    l1i = c.get("l1i_miss", 0)
    if dma == "uncached":
        l1_rd -= c.get("dma_l1_miss", 0)
        l2m -= c.get("dma_l2_miss", 0)
        l2seq -= c.get("dma_l2_miss_seq", 0)
    # an L2 miss was an L1 miss first: its L2 lookup is part of the DDR cost
    cyc = l1_rd * L2_HIT + l1_wr * L2_HIT_STORE + l1i * L2_HIT
    rand = max(0, l2m - l2seq)
    # stores' share of the misses is cheaper (buffered)
    wr_share = min(1.0, l2wr / l2m) if l2m else 0.0
    ns = mhz / 1000.0
    ddr = rand * DDR_NS * ns + l2seq * DDR_STREAM_NS * ns
    cyc += ddr * (1 - wr_share * (1 - DDR_STORE_FACTOR))
    return cyc


def dma_cycles(c, dma):
    """The extra cost of reading device-written memory, apart from mem_cycles."""
    if dma == "uncached":
        return c.get("dma_rd_tx", 0) * NC_READ_NS * NS
    return 0.0


def cycles(c, dma="cached", mhz=MHZ):
    return (core_cycles(c) + mem_cycles(c, dma, mhz) + dma_cycles(c, dma) +
            c.get("syscalls", 0) * SYSCALL_US * mhz)


def ms(cyc, mhz=MHZ):
    return cyc / (mhz * 1000.0)


# ---------------------------------------------------------- the profile file
def read_profile(path):
    names, events = None, []
    with open(path) as f:
        for line in f:
            p = line.split()
            if not p:
                continue
            if p[0] == "H":
                names = [x for x in p[1:] if "=" not in x]
            elif p[0] == "E":
                events.append({"seq": int(p[1]), "kind": p[2], "vcpu": int(p[3]), "t": int(p[4]),
                               "a": int(p[5]), "b": int(p[6]), "c": {}})
            elif p[0] == "C":
                events[-1]["c"][int(p[1])] = [int(x) for x in p[2:]]
    if names is None:
        raise SystemExit(f"{path}: not an a9prof profile")
    return names, events


def delta(names, e0, e1):
    """Counter differences between two events, per vCPU: {vcpu: {name: n}}."""
    out = {}
    for v, c1 in e1["c"].items():
        c0 = e0["c"].get(v, [0] * len(c1))
        d = {n: c1[i] - c0[i] for i, n in enumerate(names)}
        if d["insns"] > 0:
            out[v] = d
    return out


def add(a, b):
    r = dict(a)
    for k, v in b.items():
        r[k] = r.get(k, 0) + v
    return r


def sum_vcpus(d):
    r = {}
    for c in d.values():
        r = add(r, c)
    return r


# ---------------------------------------------------------------- the frames
STAGES = ["planes", "edges", "sort", "unionfind", "clusters", "segments", "chains", "quads",
          "decode", "reconcile"]
MARK_BEGIN, MARK_END = 1, 2


def read_driver_output(text):
    frames = []
    for line in text.splitlines():
        p = line.split()
        if not p:
            continue
        if p[0] == "frame":
            frames.append({"name": p[1], "detections": int(p[-1]), "stage_ms": {}, "tags": []})
        elif p[0] == "stage":
            frames[-1]["stage_ms"][p[1]] = float(p[2])
        elif p[0] == "tag":
            frames[-1]["tags"].append(line)
    return frames


def match_stages(clocks, stage_ms):
    """Assigns each timed stage to the consecutive pair of the main thread's
    clock calls whose host-time interval matches the detector's own stage
    time best, in order (dynamic programming). Returns [(stage, i)] with the
    stage spanning clocks[i]..clocks[i+1]."""
    st = [s for s in STAGES if stage_ms.get(s, 0) > 0]
    n = len(clocks)
    dur = [(clocks[i + 1]["t"] - clocks[i]["t"]) / 1e6 for i in range(n - 1)]
    INF = float("inf")
    # best[k][i]: cost of placing stages 0..k with stage k at pair i
    best = [[INF] * (n - 1) for _ in st]
    back = [[-1] * (n - 1) for _ in st]
    for k, s in enumerate(st):
        for i in range(n - 1):
            err = abs(dur[i] - stage_ms[s]) / max(stage_ms[s], 1e-3)
            if k == 0:
                best[k][i] = err
                continue
            prev = min(range(i - 1) if i >= 2 else [], key=lambda j: best[k - 1][j], default=None)
            if prev is not None and best[k - 1][prev] < INF:
                best[k][i] = best[k - 1][prev] + err
                back[k][i] = prev
    if not st:
        return []
    i = min(range(n - 1), key=lambda j: best[-1][j])
    if best[-1][i] == INF:
        raise SystemExit("a9 model: cannot find the detector's stages among its clock calls")
    res = []
    for k in range(len(st) - 1, -1, -1):
        res.append((st[k], i))
        i = back[k][i]
    res.reverse()
    return res


def analyse(names, events, frames):
    """Per frame: counters per stage and vCPU."""
    out = []
    fi = 0
    i = 0
    while i < len(events):
        e = events[i]
        if e["kind"] == "mark" and e["a"] == MARK_BEGIN and e["b"] == 1:
            j = i + 1
            while not (events[j]["kind"] == "mark" and events[j]["a"] == MARK_END and
                       events[j]["b"] == 1):
                j += 1
            clocks = [x for x in events[i + 1:j] if x["kind"] == "clk" and x["vcpu"] == 0]
            fr = frames[fi]
            stages = {}
            covered = {}
            for s, k in match_stages(clocks, fr["stage_ms"]):
                stages[s] = delta(names, clocks[k], clocks[k + 1])
                covered = {v: add(covered.get(v, {}), c) for v, c in stages[s].items()} | {
                    v: covered[v] for v in covered if v not in stages[s]}
            total = delta(names, e, events[j])
            other = {}
            for v, c in total.items():
                cv = covered.get(v, {})
                other[v] = {k: c[k] - cv.get(k, 0) for k in c}
            stages["other"] = other
            # pose: the next BEGIN 2 .. END 2
            p0 = next(k for k in range(j, len(events)) if events[k]["kind"] == "mark" and
                      events[k]["a"] == MARK_BEGIN and events[k]["b"] == 2)
            p1 = next(k for k in range(p0, len(events)) if events[k]["kind"] == "mark" and
                      events[k]["a"] == MARK_END and events[k]["b"] == 2)
            stages["pose"] = delta(names, events[p0], events[p1])
            out.append({"name": fr["name"], "detections": fr["detections"], "stages": stages})
            fi += 1
            i = p1
        i += 1
    if fi != len(frames):
        raise SystemExit(f"a9 model: {len(frames)} frames printed but {fi} marked")
    return out


ROWS = STAGES + ["other", "pose"]


def analyse_streams(names, events):
    """--streams 2: each thread's frames (detection + pose) from its own marks."""
    out = []
    open_ = {}
    for i, e in enumerate(events):
        if e["kind"] != "mark" or e["a"] not in (MARK_BEGIN, MARK_END):
            continue
        key = (e["vcpu"], e["b"])
        if e["a"] == MARK_BEGIN:
            open_[key] = i
            continue
        d = delta(names, events[open_.pop(key)], e).get(e["vcpu"], {})
        if e["b"] == 1:
            out.append({"vcpu": e["vcpu"], "detect": d})
        else:
            last = next(f for f in reversed(out) if f["vcpu"] == e["vcpu"])
            last["pose"] = d
    return out


def split(c, dma):
    """(cycles of the work itself, cycles of reading device-written memory)."""
    if dma == "uncached":
        rd = c.get("dma_rd_tx", 0) * NC_READ_NS * NS
    else:
        seq = c.get("dma_l2_miss_seq", 0)
        rd = (c.get("dma_l1_miss", 0) * L2_HIT + (c.get("dma_l2_miss", 0) - seq) * DDR_NS * NS +
              seq * DDR_STREAM_NS * NS)
    return cycles(c, dma) - rd, rd


# Stages the pool runs in phases with serial work on the main thread between
# them (union-find: the deferred merges after each phase; clusters: the
# numbering in scan order after the parallel root finding).
MIXED = {"unionfind", "clusters"}


def stage_ms(per_vcpu, dma, stage=None):
    """Modelled ms of a stage. A stage the worker pool ran on both cores (the
    second thread did at least 5 % of its instructions) takes half the
    stage's work: the pool's tasks are small and the A9's two cores equally
    fast, while which thread took how many tasks under emulation is the host's
    scheduling (the measured split is reported apart). A stage with serial
    parts inside (MIXED) takes at least the main thread's own work, which
    holds the serial parts whole: half the total would halve them too. A
    serial stage takes the main thread's work."""
    if not per_vcpu:
        return 0.0, 0.0
    sp = {v: split(c, dma) for v, c in per_vcpu.items()}
    tot = sum(c["insns"] for c in per_vcpu.values())
    off = sum(c["insns"] for v, c in per_vcpu.items() if v != 0)
    if len(sp) > 1 and off >= 0.05 * tot:
        n = len(sp)
        w, r = sum(a for a, _ in sp.values()) / n, sum(b for _, b in sp.values()) / n
        if stage in MIXED:
            w0, r0 = sp.get(0, (0.0, 0.0))
            if w0 + r0 > w + r:
                w, r = w0, r0
        return ms(w), ms(r)
    w, r = sp.get(0, (0.0, 0.0))
    return ms(w), ms(r)


def frame_table(fr, dma, invalidate_lines=0):
    rows = {}
    read = 0.0
    for s in ROWS:
        rows[s], r = stage_ms(fr["stages"].get(s, {}), dma, s)
        read += r
    if dma == "cached":
        read += ms(invalidate_lines * INVALIDATE_CYCLES_PER_LINE)
    rows["read"] = read
    return rows


def parallel_fraction(fr):
    """Share of the instructions executed off the main thread, per frame."""
    tot = sum(c["insns"] for s in ROWS for c in fr["stages"].get(s, {}).values())
    main = sum(c["insns"] for s in ROWS for v, c in fr["stages"].get(s, {}).items() if v == 0)
    return 1 - main / tot if tot else 0.0


# ----------------------------------------------------------------- running
def qemu(cmd, prof, plugins, l2size=None, cwd=None):
    opt = f"{plugins}/liba9prof.so,out={prof}" + (f",l2size={l2size}" if l2size else "")
    # -E: the cross libc's own libraries, not the multiarch libc6:armhf that
    # ld.so.cache lists (its version differs from the cross loader's, and
    # threads crash with the mix)
    r = subprocess.run(["qemu-arm", "-L", SYSROOT, "-E", f"LD_LIBRARY_PATH={SYSROOT}/lib",
                        "-plugin", opt] + cmd,
                       capture_output=True, text=True, cwd=cwd)
    if r.returncode != 0:
        sys.stderr.write(r.stdout[-2000:] + r.stderr[-2000:])
        raise SystemExit(f"a9 model: {' '.join(cmd[:2])} failed under qemu-arm")
    return r.stdout


SCENES = {
    # five tag36h11 tags at 0.8-1.8 m over clutter (as zynqtag-bench detect)
    "scene-five": ["--tag", "tag36h11,0,0.1,-0.25,-0.1,1.2,10,20,0",
                   "--tag", "tag36h11,1,0.1,0.2,-0.12,1.0,-20,0,15",
                   "--tag", "tag36h11,2,0.1,0.0,0.1,0.8", "--tag",
                   "tag36h11,3,0.1,-0.3,0.2,1.5,30,0,0", "--tag",
                   "tag36h11,4,0.1,0.35,0.2,1.8,0,-35,0",
                   "--margin", "1", "--clutter", "40", "--noise", "2"],
    # one close, tilted tag
    "scene-near": ["--tag", "tag36h11,7,0.1,0.02,0.0,0.35,25,-15,5", "--margin", "1",
                   "--clutter", "10", "--noise", "1.5", "--gradient", "0.3,0.2"],
    # twelve small far tags
    "scene-far": sum([["--tag", f"tag36h11,{10 + i},0.1,{-0.9 + 0.36 * (i % 6):.2f},"
                       f"{-0.35 + 0.7 * (i // 6):.2f},3.0"] for i in range(12)], []) +
                 ["--clutter", "60", "--noise", "2", "--motion", "1.5,30"],
}
REAL_SMALL = ["apriltag_tag1_640_480.jpg", "2024_Amp_42in.jpg"]


def prepare_frames(build, outdir, full):
    os.makedirs(outdir, exist_ok=True)
    render = os.path.join(build, "bin", "zynqtag-render")
    prep = os.path.join(build, "a9", "zt-a9-prepare")
    scenes = SCENES if full else {"scene-five": SCENES["scene-five"]}
    frames = {"tag36h11": [], "tag16h5": []}
    for name, args in scenes.items():
        dst = os.path.join(outdir, name + ".pgm")
        if not os.path.exists(dst):
            subprocess.run([render, "-o", dst, "--json", os.devnull, "--supersample", "3"] + args,
                           check=True, stdout=subprocess.DEVNULL)
        frames["tag36h11"].append(dst)
    real = os.path.join(ROOT, "..", "shared", "real")
    if full:
        photos = sorted(glob.glob(os.path.join(real, "2024_*.jpg"))) + [
            os.path.join(real, "apriltag_tag1_640_480.jpg")]
        p16 = sorted(glob.glob(os.path.join(real, "2023_AprilTags_*.png")))
    else:
        photos, p16 = [os.path.join(real, n) for n in REAL_SMALL], []
    for fam, lst in (("tag36h11", photos), ("tag16h5", p16)):
        for p in lst:
            if not os.path.exists(p):
                raise SystemExit(f"a9 model: {p} is missing (../shared/real)")
            dst = os.path.join(outdir, os.path.splitext(os.path.basename(p))[0] + ".pgm")
            if not os.path.exists(dst):
                subprocess.run([prep, outdir, p], check=True)
            frames[fam].append(dst)
    return {f: v for f, v in frames.items() if v}


def run_config(args, frames, mode, threads, workdir, streams=1):
    """All frames of all families in one mode: per-frame analyses + driver text."""
    res = []
    for fam, paths in frames.items():
        prof = os.path.join(workdir, f"{mode}-{threads}t-{streams}s-{fam}.prof")
        opts = ["--mode", mode, "--threads", str(threads), "--streams", str(streams),
                "--family", fam]
        cmd = [os.path.join(args.armhf, "a9", "zt-a9-frames")] + opts + paths
        text = qemu(cmd, prof, args.plugins)
        names, events = read_profile(prof)
        drv = read_driver_output(text)
        if streams > 1:
            res += analyse_streams(names, events)
        else:
            for fr, an in zip(drv, analyse(names, events, drv)):
                an["tags"] = fr["tags"]
                an["family"] = fam
                res.append(an)
        if args.host_check:
            host = subprocess.run(
                [os.path.join(args.build, "a9", "zt-a9-frames"), "--no-times"] + opts + paths,
                capture_output=True, text=True, check=True).stdout
            arm = "\n".join(line for line in text.splitlines() if not line.startswith("stage "))
            if arm.strip() != host.strip():
                raise SystemExit(f"a9 model: the armhf build's detections differ from the "
                                 f"host's ({mode}, {threads} threads, {streams} streams, {fam})")
    return res


def mean(xs):
    return sum(xs) / len(xs) if xs else 0.0


def summarize(per_frame, dma, invalidate):
    tabs = [frame_table(fr, dma, invalidate.get(fr["name"], 0)) for fr in per_frame]
    keys = ROWS + ["read"]
    return {k: mean([t[k] for t in tabs]) for k in keys}


def streams_summary(per_frame, dma, invalidate_lines):
    """Two detectors, one per core, each on its own frames, running at once."""
    t = []
    read = []
    for fr in per_frame:
        c = add(fr["detect"], fr.get("pose", {}))
        work, rd = split(c, dma)
        if dma == "cached":
            rd += invalidate_lines * INVALIDATE_CYCLES_PER_LINE
        t.append(ms(work + rd))
        read.append(ms(rd))
    per = mean(t)
    return {"per_frame_per_core": per, "read": mean(read), "frame_period": per / 2}


def cmd_run(args):
    out = args.out
    os.makedirs(out, exist_ok=True)
    calib = None
    if args.calibration:
        if not os.path.exists(args.calibration):
            raise SystemExit(f"a9 model: no calibration {args.calibration} (make a9-calibrate)")
        with open(args.calibration) as f:
            calib = json.load(f)
        CPI["alu"] = CPI["it"] = calib["fitted"]["alu_cpi"]
    frames = prepare_frames(args.build, os.path.join(out, "frames"), args.set == "full")
    nframes = sum(len(v) for v in frames.values())
    # The six configurations are independent qemu-arm processes, each on one
    # host core (but the 2-thread ones): as many at a time as there are cores.
    plan = {(mode, th): (mode, th, 1) for mode in ("cpu", "fpga") for th in (1, 2)}
    plan.update({(mode, "2s"): (mode, 1, 2) for mode in ("cpu", "fpga")})
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        futures = {k: pool.submit(run_config, args, frames, m, th, out, streams=st)
                   for k, (m, th, st) in plan.items()}
        configs = {k: f.result() for k, f in futures.items()}
    # lines of the planes (and the camera frame) the driver invalidates per frame
    plane_lines = (640 * 2 * 480 * 2 + 640 * 480) // 32
    inval_fpga = {fr["name"]: plane_lines for fr in configs[("fpga", 1)]}
    inval_cpu = {fr["name"]: 640 * 480 // 32 for fr in configs[("cpu", 1)]}
    table = {}
    table["cpu_1core"] = summarize(configs[("cpu", 1)], "cached", inval_cpu)
    table["cpu_2cores"] = summarize(configs[("cpu", 2)], "cached", inval_cpu)
    table["fpga_1core"] = summarize(configs[("fpga", 1)], "cached", inval_fpga)
    table["fpga_2cores"] = summarize(configs[("fpga", 2)], "cached", inval_fpga)
    table["fpga_uncached_1core"] = summarize(configs[("fpga", 1)], "uncached", {})
    table["fpga_uncached_2cores"] = summarize(configs[("fpga", 2)], "uncached", {})
    for k, t in table.items():
        t["total"] = sum(t[r] for r in ROWS + ["read"])
        if k.startswith("fpga"):
            t["planes"] = 0.0
            # the core makes frame N+1's planes while the CPU detects on frame N
            t["frame_period"] = max(t["total"], FPGA_MS)
            t["latency"] = t["total"] + FPGA_MS
        else:
            t["frame_period"] = t["total"]
            t["latency"] = t["total"]
        t["fps"] = 1000.0 / t["frame_period"]
    two = {
        "cpu": streams_summary(configs[("cpu", "2s")], "cached", 640 * 480 // 32),
        "fpga": streams_summary(configs[("fpga", "2s")], "cached", plane_lines),
        "fpga_uncached": streams_summary(configs[("fpga", "2s")], "uncached", 0),
    }
    for k, v in two.items():
        if k.startswith("fpga"):
            v["frame_period"] = max(v["frame_period"], FPGA_MS)
        v["fps"] = 1000.0 / v["frame_period"]
    pf = mean([parallel_fraction(fr) for fr in configs[("cpu", 2)]])
    pf_fpga = mean([parallel_fraction(fr) for fr in configs[("fpga", 2)]])
    counts = {}
    for fr in configs[("cpu", 1)]:
        for s in ROWS:
            for c in fr["stages"].get(s, {}).values():
                for k in ("insns", "l1d_rd_miss", "l1d_wr_miss", "l2_miss", "neon_q_alu",
                          "neon_ls", "load", "store", "branch"):
                    counts.setdefault(s, {}).setdefault(k, 0)
                    counts[s][k] += c.get(k, 0) / len(configs[("cpu", 1)])
    report = {
        "set": args.set,
        "frames": nframes,
        "frame_names": [fr["name"] for fr in configs[("cpu", 1)]],
        "clock_mhz": MHZ,
        "fps": {k: round(table[k]["fps"], 2) for k in
                ("cpu_1core", "cpu_2cores", "fpga_1core", "fpga_2cores",
                 "fpga_uncached_1core", "fpga_uncached_2cores")},
        "fps_two_frames_in_flight": {k + "_2cores": round(v["fps"], 2) for k, v in two.items()},
        "two_frames_in_flight_ms": {k: {a: round(b, 4) for a, b in v.items()}
                                    for k, v in two.items()},
        "calibration_error_pct": calib["error_pct"] if calib else None,
        "calibration": calib,
        "ms": {k: {r: round(v, 4) for r, v in t.items()} for k, t in table.items()},
        "parallel_fraction_insns": {"cpu": round(pf, 4), "fpga": round(pf_fpga, 4)},
        "counts_cpu_1core_per_frame": {s: {k: round(v) for k, v in c.items()}
                                       for s, c in counts.items()},
        "detections": {fr["name"]: fr["tags"] for fr in configs[("cpu", 1)]},
        "costs": {"cpi": CPI, "per_reg": PER_REG, "branch_miss_rate": BRANCH_MISS_RATE,
                  "branch_miss_cycles": BRANCH_MISS_CYCLES, "l2_hit_cycles": L2_HIT,
                  "l2_hit_store_cycles": L2_HIT_STORE, "ddr_ns": DDR_NS,
                  "ddr_stream_ns": DDR_STREAM_NS, "ddr_store_factor": DDR_STORE_FACTOR,
                  "nc_read_ns": NC_READ_NS,
                  "invalidate_cycles_per_line": INVALIDATE_CYCLES_PER_LINE,
                  "syscall_us": SYSCALL_US, "fpga_ms": FPGA_MS},
    }
    with open(os.path.join(out, "report.json"), "w") as f:
        json.dump(report, f, indent=1)
    text = format_table(table, report)
    with open(os.path.join(out, "table.md"), "w") as f:
        f.write(text)
    print(text)
    check_targets(report, args)


LABELS = {"planes": "planes (blur, gradient, theta)", "edges": "edges", "sort": "edge sort",
          "unionfind": "union-find", "clusters": "clusters", "segments": "segments",
          "chains": "chains", "quads": "quads", "decode": "decode", "reconcile": "reconcile",
          "other": "detector glue", "pose": "pose (every tag)",
          "read": "reading the frame/planes (DMA buffers)"}


def format_table(table, report):
    cols = [("cpu_1core", "CPU, 1 core"), ("cpu_2cores", "CPU, 2 cores"),
            ("fpga_1core", "FPGA, 1 core"), ("fpga_2cores", "FPGA, 2 cores"),
            ("fpga_uncached_2cores", "FPGA, 2 cores, uncached planes")]
    err = report["calibration_error_pct"]
    lines = [f"Modelled Cortex-A9 at {MHZ:.0f} MHz, ms per 640x480 frame, mean of "
             f"{report['frames']} frames ({report['set']} set); calibration error "
             + (f"{err:+.1f} %" if err is not None else "not measured (make a9-calibrate)"),
             "", "| stage | " + " | ".join(c[1] for c in cols) + " |",
             "|---|" + "---|" * len(cols)]
    for r in ROWS + ["read"]:
        lines.append(f"| {LABELS[r]} | " +
                     " | ".join(f"{table[c][r]:.2f}" for c, _ in cols) + " |")
    lines.append("| **total (CPU)** | " + " | ".join(f"**{table[c]['total']:.2f}**"
                                                    for c, _ in cols) + " |")
    lines.append("| frame period (FPGA core pipelined: max(CPU, %.2f ms)) | " % FPGA_MS +
                 " | ".join(f"{table[c]['frame_period']:.2f}" for c, _ in cols) + " |")
    lines.append("| **FPS** | " + " | ".join(f"**{table[c]['fps']:.1f}**" for c, _ in cols) +
                 " |")
    tw = report["two_frames_in_flight_ms"]
    lines.append("")
    lines.append("Two frames in flight instead (two detectors, one per core, each on its own "
                 "frame, running at once; the latency stays one core's):")
    lines.append("")
    lines.append("| | CPU | FPGA | FPGA, uncached planes |")
    lines.append("|---|---|---|---|")
    lines.append("| ms per frame on its core | " + " | ".join(
        f"{tw[k]['per_frame_per_core']:.2f}" for k in ("cpu", "fpga", "fpga_uncached")) + " |")
    lines.append("| **FPS** | " + " | ".join(
        f"**{1000 / tw[k]['frame_period']:.1f}**" for k in ("cpu", "fpga", "fpga_uncached")) +
        " |")
    pf = report["parallel_fraction_insns"]
    lines.append("")
    lines.append(f"Instructions off the main thread with 2 workers: {100 * pf['cpu']:.0f} % "
                 f"(CPU planes), {100 * pf['fpga']:.0f} % (FPGA planes).")
    return "\n".join(lines) + "\n"


def check_targets(report, args):
    if not args.targets:
        return
    fps = report["fps"]
    bad = []
    if fps["fpga_2cores"] < 30:
        bad.append(f"FPGA planes + detection on 2 cores: {fps['fpga_2cores']:.1f} FPS < 30")
    if fps["cpu_2cores"] < 10:
        bad.append(f"CPU only on 2 cores: {fps['cpu_2cores']:.1f} FPS < 10")
    for b in bad:
        print("a9 model: target missed: " + b, file=sys.stderr)
    if bad:
        raise SystemExit(1)


# ------------------------------------------------------------- calibration
# The published figure: 7-cpu.com's 7-Zip LZMA benchmark table, "Samsung
# Exynos 4210 (Cortex-A9) 2 cores", one thread at 1200 MHz: compressing 790
# MIPS, decompressing 1080 MIPS. The Exynos 4210 has a 1 MB L2; the model runs
# with that L2 and clock (its DDR latency in ns as the Zynq's).
PUBLISHED = {"cpu": "Samsung Exynos 4210 (Cortex-A9), 1 thread", "mhz": 1200.0,
             "l2_bytes": 1 << 20, "compress_mips": 790.0, "decompress_mips": 1080.0,
             "source": "7-cpu.com, 7-Zip LZMA benchmark table (ARM section)"}
SEVENZIP_ARGS = ["b", "-mmt1", "-md22", "1"]


def fetch_7zip(out):
    """Debian's armhf 7zip, unpacked (not installed) under out/."""
    ver = subprocess.run(["apt-cache", "policy", "7zip:armhf"], capture_output=True,
                         text=True).stdout
    m = re.search(r"Candidate: (\S+)", ver)
    if not m or m.group(1) == "(none)":
        raise SystemExit("a9 calibrate: no armhf 7zip package (apt-get update; "
                         "dpkg --add-architecture armhf, scripts/setup.sh does both)")
    ver = m.group(1)
    root = os.path.join(out, "7zip-" + ver.replace(":", "_"))
    exe = os.path.join(root, "usr", "bin", "7zz")
    if not os.path.exists(exe):
        os.makedirs(out, exist_ok=True)
        for f in glob.glob(os.path.join(out, "7zip_*_armhf.deb")):
            os.remove(f)
        subprocess.run(["apt-get", "download", "-q", f"7zip:armhf={ver}"], cwd=out, check=True,
                       stdout=subprocess.DEVNULL)
        deb = glob.glob(os.path.join(out, "7zip_*_armhf.deb"))[0]
        subprocess.run(["dpkg-deb", "-x", deb, root], check=True)
    return ver, exe


def parse_7z(text):
    """(compress rating, decompress rating) of the one dictionary line."""
    for line in text.splitlines():
        m = re.match(r"\s*(\d+):\s+(\d+)\s+(\d+)\s+(\d+)\s+(\d+)\s+\|\s+(\d+)\s+(\d+)\s+"
                     r"(\d+)\s+(\d+)", line)
        if m:
            return float(m.group(5)), float(m.group(9))
    raise SystemExit("a9 calibrate: no rating line in 7zz's output")


def sevenzip_phases(names, events):
    """The compress and decompress phases: 7-Zip calls the clock (and times())
    at every progress point and allocates its buffers between the phases, so
    an interval with more than one system call besides the clock separates
    them. Returns [(first, last)] event indices of the two longest runs."""
    clk = [i for i, e in enumerate(events) if e["kind"] == "clk" and 0 in e["c"]]
    runs, cur = [], [clk[0]]
    for a, b in zip(clk, clk[1:]):
        sc = events[b]["c"][0][names.index("syscalls")] - events[a]["c"][0][names.index("syscalls")]
        if sc > 1:
            runs.append(cur)
            cur = [b]
        else:
            cur.append(b)
    runs.append(cur)
    # the freq test comes first; the benchmark phases are the two runs after it
    # with the most clock calls
    big = sorted(sorted(runs, key=len, reverse=True)[:2], key=lambda r: r[0])
    if len(big) < 2 or min(len(r) for r in big) < 4:
        raise SystemExit("a9 calibrate: cannot find 7-Zip's two benchmark phases")
    return [(r[0], r[-1]) for r in big]


def cmd_calibrate(args):
    out = os.path.join(args.out, "calib")
    ver, exe = fetch_7zip(out)
    with open(os.path.join(args.plugins, ".stamp")) as f:
        key = f"{ver} {f.read().strip()} {' '.join(SEVENZIP_ARGS)} {PUBLISHED['l2_bytes']}"
    prof = os.path.join(out, "7zz.prof")
    txt = os.path.join(out, "7zz.out")
    keyf = os.path.join(out, "7zz.key")
    if not (os.path.exists(keyf) and open(keyf).read() == key and os.path.exists(txt)):
        print(f"a9 calibrate: running 7zz {' '.join(SEVENZIP_ARGS)} (7zip {ver}) under "
              "qemu-arm with the a9prof plugin (a few minutes)", flush=True)
        text = qemu([exe] + SEVENZIP_ARGS, prof, args.plugins, l2size=PUBLISHED["l2_bytes"])
        with open(txt, "w") as f:
            f.write(text)
        with open(keyf, "w") as f:
            f.write(key)
    text = open(txt).read()
    r_c, r_d = parse_7z(text)
    names, events = read_profile(prof)
    mhz = PUBLISHED["mhz"]
    phases = {}
    for label, (a, b), rating in zip(("compress", "decompress"), sevenzip_phases(names, events),
                                     (r_c, r_d)):
        d = delta(names, events[a], events[b])[0]
        t_host = (events[b]["t"] - events[a]["t"]) / 1e9
        # 7-Zip's rating is its instruction count for the phase over the time:
        # printed rating x host time = that count; the board's time = count / published
        phases[label] = {"c": d, "commands": rating * t_host * 1e6, "printed": rating,
                         "t_host": t_host, "pub": PUBLISHED[label + "_mips"]}

    def evaluate(cpi_alu):
        saved = dict(CPI)
        CPI["alu"] = CPI["it"] = cpi_alu
        try:
            res = {}
            for label, ph in phases.items():
                t_model = cycles(ph["c"], mhz=mhz) / (mhz * 1e6)
                mips = ph["commands"] / t_model / 1e6
                res[label] = {"printed_under_qemu_mips": ph["printed"],
                              "host_s": round(ph["t_host"], 3), "model_s": round(t_model, 4),
                              "instructions": ph["c"]["insns"], "model_mips": round(mips, 1),
                              "published_mips": ph["pub"],
                              "error_pct": round(100 * (mips - ph["pub"]) / ph["pub"], 1),
                              "core_share": round(core_cycles(ph["c"]) /
                                                  cycles(ph["c"], mhz=mhz), 3)}
            return res
        finally:
            CPI.clear()
            CPI.update(saved)

    prior = evaluate(CPI["alu"])
    # one parameter fitted on decompression (94 % core-bound): the integer
    # ALU's effective cycles per instruction, which takes in what the model
    # prices as averages (dual-issue pairing, dependences, mispredictions);
    # compression (memory-bound) is held out and is the calibration error
    dd = phases["decompress"]
    need = dd["commands"] / (dd["pub"] * 1e6) * mhz * 1e6  # cycles on the board
    have = cycles(dd["c"], mhz=mhz)
    alu_n = dd["c"]["alu"] + dd["c"]["it"]
    fitted = CPI["alu"] + (need - have) / alu_n
    post = evaluate(fitted)
    calib = {"program": f"7zz {' '.join(SEVENZIP_ARGS)} (Debian 7zip {ver}, armhf)",
             "published": PUBLISHED,
             "a_priori": {"alu_cpi": CPI["alu"], "phases": prior},
             "fitted": {"alu_cpi": round(fitted, 4), "on": "decompress", "phases": post},
             "held_out": "compress",
             "error_pct": post["compress"]["error_pct"],
             "a_priori_error_pct": round(100 * (
                 (prior["compress"]["model_mips"] + prior["decompress"]["model_mips"]) /
                 (PUBLISHED["compress_mips"] + PUBLISHED["decompress_mips"]) - 1), 1)}
    with open(os.path.join(args.out, "calibration.json"), "w") as f:
        json.dump(calib, f, indent=1)
    for name, res in (("a priori", prior), (f"ALU CPI fitted to {fitted:.3f}", post)):
        print(f"{name}: " + "; ".join(
            f"{k} model {v['model_mips']:.0f} MIPS, published {v['published_mips']:.0f} "
            f"({v['error_pct']:+.1f} %)" for k, v in res.items()))
    print(f"calibration error (compression, held out): {calib['error_pct']:+.1f} %")
    if args.recorded and os.path.exists(args.recorded):
        with open(args.recorded) as f:
            rec = json.load(f)
        print(f"recorded ({args.recorded}, what make a9-model uses): ALU CPI "
              f"{rec['fitted']['alu_cpi']:.3f}, calibration error {rec['error_pct']:+.1f} %; "
              "make a9-calibration-update records this run instead")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--build", default="build")
    r.add_argument("--armhf", default="build-armhf")
    r.add_argument("--plugins", default=None)
    r.add_argument("--out", default=None)
    r.add_argument("--set", choices=("small", "full"), default="small")
    r.add_argument("--calibration", default=None)
    r.add_argument("--host-check", action="store_true")
    r.add_argument("--targets", action="store_true", help="fail if a target is missed")
    c = sub.add_parser("calibrate")
    c.add_argument("--build", default="build")
    c.add_argument("--plugins", default=None)
    c.add_argument("--out", default=None)
    c.add_argument("--recorded", default=None, help="the recorded calibration, printed beside this run's")
    a = ap.parse_args()
    if a.cmd == "run":
        a.plugins = a.plugins or os.path.join(a.build, "a9", "plugins")
        a.out = a.out or os.path.join(a.build, "a9")
        cmd_run(a)
    else:
        a.plugins = a.plugins or os.path.join(a.build, "a9", "plugins")
        a.out = a.out or os.path.join(a.build, "a9")
        cmd_calibrate(a)


if __name__ == "__main__":
    main()
