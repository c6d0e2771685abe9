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


def mem_cycles(c, dma="cached"):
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
    ddr = rand * DDR_NS * NS + l2seq * DDR_STREAM_NS * NS
    cyc += ddr * (1 - wr_share * (1 - DDR_STORE_FACTOR))
    return cyc


def dma_cycles(c, dma):
    """The extra cost of reading device-written memory, apart from mem_cycles."""
    if dma == "uncached":
        return c.get("dma_rd_tx", 0) * NC_READ_NS * NS
    return 0.0


def cycles(c, dma="cached"):
    return (core_cycles(c) + mem_cycles(c, dma) + dma_cycles(c, dma) +
            c.get("syscalls", 0) * SYSCALL_US * MHZ)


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


def split(c, dma):
    """(cycles of the work itself, cycles of reading device-written memory)."""
    if dma == "uncached":
        rd = c.get("dma_rd_tx", 0) * NC_READ_NS * NS
    else:
        seq = c.get("dma_l2_miss_seq", 0)
        rd = (c.get("dma_l1_miss", 0) * L2_HIT + (c.get("dma_l2_miss", 0) - seq) * DDR_NS * NS +
              seq * DDR_STREAM_NS * NS)
    return cycles(c, dma) - rd, rd


def stage_ms(per_vcpu, dma):
    """Modelled ms of a stage: the slowest vCPU's (the pool waits for all)."""
    if not per_vcpu:
        return 0.0, 0.0
    sp = {v: split(c, dma) for v, c in per_vcpu.items()}
    crit = max(sp, key=lambda v: sum(sp[v]))
    return ms(sp[crit][0]), ms(sp[crit][1])


def frame_table(fr, dma, invalidate_lines=0):
    rows = {}
    read = 0.0
    for s in ROWS:
        rows[s], r = stage_ms(fr["stages"].get(s, {}), dma)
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


def run_config(args, frames, mode, threads, workdir):
    """All frames of all families in one mode: per-frame analyses + driver text."""
    res = []
    for fam, paths in frames.items():
        prof = os.path.join(workdir, f"{mode}-{threads}t-{fam}.prof")
        cmd = [os.path.join(args.armhf, "a9", "zt-a9-frames"), "--mode", mode, "--threads",
               str(threads), "--family", fam] + paths
        text = qemu(cmd, prof, args.plugins)
        names, events = read_profile(prof)
        drv = read_driver_output(text)
        for fr, an in zip(drv, analyse(names, events, drv)):
            an["tags"] = fr["tags"]
            an["family"] = fam
            res.append(an)
        if args.host_check:
            host = subprocess.run(
                [os.path.join(args.build, "a9", "zt-a9-frames"), "--no-times", "--mode", mode,
                 "--threads", str(threads), "--family", fam] + paths,
                capture_output=True, text=True, check=True).stdout
            arm = "\n".join(line for line in text.splitlines() if not line.startswith("stage "))
            if arm.strip() != host.strip():
                raise SystemExit(f"a9 model: the armhf build's detections differ from the "
                                 f"host's ({mode}, {threads} threads, {fam})")
    return res


def mean(xs):
    return sum(xs) / len(xs) if xs else 0.0


def summarize(per_frame, dma, invalidate):
    tabs = [frame_table(fr, dma, invalidate.get(fr["name"], 0)) for fr in per_frame]
    keys = ROWS + ["read"]
    return {k: mean([t[k] for t in tabs]) for k in keys}


def cmd_run(args):
    out = args.out
    os.makedirs(out, exist_ok=True)
    frames = prepare_frames(args.build, os.path.join(out, "frames"), args.set == "full")
    nframes = sum(len(v) for v in frames.values())
    configs = {}
    for mode in ("cpu", "fpga"):
        for th in (1, 2):
            configs[(mode, th)] = run_config(args, frames, mode, th, out)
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
    calib = None
    if args.calibration and os.path.exists(args.calibration):
        with open(args.calibration) as f:
            calib = json.load(f)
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
    a = ap.parse_args()
    if a.cmd == "run":
        a.plugins = a.plugins or os.path.join(a.build, "a9", "plugins")
        a.out = a.out or os.path.join(a.build, "a9")
        cmd_run(a)


if __name__ == "__main__":
    main()
