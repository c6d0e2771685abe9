#!/usr/bin/env node
// zynqtag-track checked by an independent MAVLink implementation: node-mavlink
// 2.x (npm; its message definitions, CRC extras and serializer are generated
// from the MAVLink XML by its authors, not by zynqtag).
//
//   node check_mavlink.cjs --mode udp|serial|video --bin BUILD/bin --work DIR
//        --node-modules BUILD/npm/node_modules
//        [--make-video PATH]   (mode video: the zt-track-make-video test program)
//
// Renders a flight over a tag with zynqtag-render (exact ground truth per
// frame, a lens with distortion, noise; one frame without the tag), runs
// zynqtag-track on it, sending MAVLink to a UDP socket of this script
// (mode udp, image sequence), to a pseudo-terminal made by socat (mode serial),
// or from a video file (mode video, MJPEG AVI written by zt-track-make-video),
// and checks every message:
//   - each parses (node-mavlink's splitter checks STX, length and the CRC with
//     its own CRC_EXTRA table), nothing is skipped as invalid;
//   - node-mavlink's own serializer, given the decoded values and the same
//     sequence/system/component ids, yields the very same bytes (field order
//     by size, extension fields, trailing-zero truncation, CRC);
//   - sequence numbers count up by one (mod 256) from 0; sysid 1, compid 191;
//   - HEARTBEAT: MAV_TYPE_ONBOARD_CONTROLLER, MAV_AUTOPILOT_INVALID, ACTIVE, v3;
//   - one LANDING_TARGET per frame with the tag in view: distance within 1 %
//     and angle_x / angle_y within 0.2 degree of the render's truth, body-frame
//     position (camera pointing down, image top forward) within 1 % of the
//     distance, q within 0.5 degree; time_usec = the frame's capture time;
//   - VISION_POSITION_ESTIMATE: the camera's position in the tag's NED frame
//     within 1 % of the distance, roll / pitch / yaw within 0.5 degree,
//     covariance positive on its diagonal, reset_counter 0 until the tag is
//     lost, 1 after it is found again.
// Ends with "N passed, M failed"; exit status 1 on any failure.
'use strict';
const fs = require('fs');
const path = require('path');
const dgram = require('dgram');
const { spawn, spawnSync } = require('child_process');

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
const mode = args.mode || 'udp';
const bin = args.bin;
const work = args.work;
const nm = args['node-modules'];
if (!nm || (mode === 'vm' ? !(args.capture && args.json && args.truth) : !(bin && work))) {
  console.error('usage: check_mavlink.cjs --mode udp|serial|video --bin DIR --work DIR --node-modules DIR [--make-video PATH]\n' +
    '       check_mavlink.cjs --mode vm --capture UDP.bin --json TRACK.jsonl --truth DIR --node-modules DIR');
  process.exit(2);
}
let mavlink;
try {
  mavlink = require(path.join(nm, 'node-mavlink'));
} catch (e) {
  console.error(`check_mavlink: node-mavlink not found under ${nm} (make test installs it: make track-npm): ${e.message}`);
  process.exit(1);
}
const { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common } = mavlink;
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };

let passed = 0, failed = 0;
function check(ok, what) {
  if (ok) passed++;
  else { failed++; console.log(`FAIL ${what}`); }
}
const deg = (r) => r * 180 / Math.PI;

// ---- the scene: a descent over tag36h11 id 3, 0.16 m ---------------------------
const W = 640, H = 480;
const CAM = [500, 500, 319.5, 239.5, -0.05, 0.01, 0, 0];
const SIZE = 0.16;
const poses = [];
for (let k = 0; k < 10; k++) {
  const s = k / 9;
  poses.push([0.12 - 0.2 * s, -0.08 + 0.12 * s, 2.2 - 1.5 * s, 12 - 20 * s, -10 + 25 * s, 30 - 50 * s]);
}
poses.splice(5, 0, null);  // frame 5: the tag is out of view (tracking lost, found in frame 6)
const truth = [];
if (mode !== 'vm') {
fs.rmSync(work, { recursive: true, force: true });
fs.mkdirSync(work, { recursive: true });
poses.forEach((p, i) => {
  const name = path.join(work, `frame-${String(i).padStart(3, '0')}`);
  const tag = p ? `tag36h11,3,${SIZE},${p.join(',')}` : `tag36h11,3,${SIZE},4,0,1`;
  const r = spawnSync(path.join(bin, 'zynqtag-render'), ['-o', `${name}.pgm`, '--json', `${name}.json`,
    '--size', `${W}x${H}`, '--camera', CAM.join(','), '--tag', tag, '--noise', '1.5', '--seed', String(i + 1),
    '--clutter', '6'], { encoding: 'utf8' });
  if (r.status !== 0) { console.error(`zynqtag-render failed: ${r.stderr}`); process.exit(1); }
  const t = JSON.parse(fs.readFileSync(`${name}.json`, 'utf8')).tags[0];
  truth.push(t.in_image && !t.occluded ? t : null);
});
}
const inView = truth.filter((t) => t).length;

// ---- run zynqtag-track ---------------------------------------------------------
const jsonOut = mode === 'vm' ? args.json : path.join(work, 'track.jsonl');
function trackArgs(link, source) {
  return ['--source', source, '--camera', CAM.join(','), '--tag-size', String(SIZE),
    '--mavlink', link, '--json', jsonOut, '--stats', '0'];
}

function runTrack(argv) {
  return new Promise((resolve) => {
    const p = spawn(path.join(bin, 'zynqtag-track'), argv, { stdio: ['ignore', 'inherit', 'pipe'] });
    let err = '';
    p.stderr.on('data', (d) => { err += d; });
    p.on('close', (code) => resolve({ code, err }));
  });
}

async function viaUdp(source) {
  const sock = dgram.createSocket('udp4');
  const datagrams = [];
  sock.on('message', (m) => datagrams.push(Buffer.from(m)));
  await new Promise((r) => sock.bind(0, '127.0.0.1', r));
  const port = sock.address().port;
  const res = await runTrack(trackArgs(`udp:127.0.0.1:${port}`, source));
  await new Promise((r) => setTimeout(r, 300));
  sock.close();
  return { res, chunks: datagrams, datagrams: true };
}

async function viaSerial(source) {
  // socat holds the pty master and writes what the slave receives to a file
  const tty = path.join(work, 'ttyZT');
  const cap = path.join(work, 'serial.bin');
  const socat = spawn('socat', ['-u', `PTY,link=${tty},raw,echo=0`, `CREATE:${cap}`], { stdio: 'inherit' });
  for (let i = 0; i < 50 && !fs.existsSync(tty); i++) await new Promise((r) => setTimeout(r, 100));
  if (!fs.existsSync(tty)) { console.error('socat made no pty'); process.exit(1); }
  const res = await runTrack(trackArgs(`serial:${tty}:115200`, source));
  await new Promise((r) => setTimeout(r, 500));
  socat.kill('SIGTERM');
  await new Promise((r) => socat.on('close', r));
  return { res, chunks: [fs.readFileSync(cap)], datagrams: false };
}

// the split packets of a byte stream (or one datagram), through node-mavlink
function parse(chunks, datagrams) {
  return new Promise((resolve) => {
    let crcErrors = 0;
    const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => { crcErrors++; } });
    const parser = splitter.pipe(new MavLinkPacketParser());
    const packets = [];
    parser.on('data', (p) => packets.push(p));
    parser.on('end', () => resolve({ packets, crcErrors, invalid: splitter.invalidPackages }));
    for (const c of chunks) splitter.write(c);
    splitter.end();
  });
}

// the VM bench's capture (zt-udp-recv records: u32 length, u64 receive time, bytes)
function fromCapture(file) {
  const b = fs.readFileSync(file);
  const chunks = [], times = [];
  for (let o = 0; o + 12 <= b.length;) {
    const n = b.readUInt32LE(o);
    times.push(Number(b.readBigUInt64LE(o + 4)));
    chunks.push(b.subarray(o + 12, o + 12 + n));
    o += 12 + n;
  }
  return { res: { code: 0, err: '' }, chunks, times, datagrams: true };
}

(async () => {
  let source = mode === 'vm' ? null : path.join(work, 'frame-%03d.pgm');
  if (mode === 'video') {
    source = path.join(work, 'flight.avi');
    const r = spawnSync(args['make-video'] || path.join(bin, 'zt-track-make-video'), [source, '10', path.join(work, 'frame-%03d.pgm')], { encoding: 'utf8' });
    if (r.status !== 0) { console.error(`zt-track-make-video failed: ${r.stderr}`); process.exit(1); }
  }
  const got = mode === 'vm' ? fromCapture(args.capture) : mode === 'serial' ? await viaSerial(source) : await viaUdp(source);
  // vm: the loop plays a few scenes in turn; a message belongs to the scene whose
  // distance is nearest (the scenes are 0.5 m and more apart)
  const scenes = mode === 'vm' ? fs.readdirSync(args.truth).filter((n) => /^truth-.*\.json$/.test(n)).sort()
    .map((n) => JSON.parse(fs.readFileSync(path.join(args.truth, n), 'utf8')).tags[0]) : [];
  const sceneSeen = scenes.map(() => 0);
  const truthOf = (frame, dist) => {
    if (mode !== 'vm') return truth[frame];
    let best = 0;
    scenes.forEach((t, i) => { if (Math.abs(Math.hypot(...t.pose.t) - dist) < Math.abs(Math.hypot(...scenes[best].pose.t) - dist)) best = i; });
    sceneSeen[best]++;
    return scenes[best];
  };
  check(got.res.code === 0, `zynqtag-track exited ${got.res.code}: ${got.res.err}`);
  const frames = fs.readFileSync(jsonOut, 'utf8').trim().split('\n').map((l) => JSON.parse(l)).filter((o) => o.image);
  if (mode !== 'vm') check(frames.length === poses.length, `JSON lines for ${frames.length} frames, expected ${poses.length}`);
  const withTarget = mode === 'vm' ? frames.filter((f) => f.mavlink && f.mavlink.landing_target).length : inView;
  if (mode === 'vm') check(withTarget >= 10, `only ${withTarget} frames with the tag (of ${frames.length})`);
  const byTime = new Map(frames.map((f) => [String(f.capture_us), f]));

  const { packets, crcErrors, invalid } = await parse(got.chunks, got.datagrams);
  const total = got.chunks.reduce((n, c) => n + c.length, 0);
  check(crcErrors === 0, `${crcErrors} CRC errors`);
  check(invalid === 0, `${invalid} invalid packets`);
  check(packets.reduce((n, p) => n + p.buffer.length, 0) === total, 'every byte belongs to a packet');
  if (got.datagrams) check(packets.length === got.chunks.length, `${packets.length} packets in ${got.chunks.length} datagrams`);

  const proto = new MavLinkProtocolV2(1, 191);
  const counts = { 0: 0, 149: 0, 102: 0 };
  const lts = [], vpes = [];
  packets.forEach((p, i) => {
    const h = p.header;
    check(h.magic === 0xfd, `packet ${i}: STX ${h.magic}`);
    check(h.seq === i % 256, `packet ${i}: sequence ${h.seq}`);
    check(h.sysid === 1 && h.compid === 191, `packet ${i}: sysid ${h.sysid} compid ${h.compid}`);
    const clazz = REGISTRY[h.msgid];
    if (!clazz) { check(false, `packet ${i}: unknown msgid ${h.msgid}`); return; }
    counts[h.msgid] = (counts[h.msgid] || 0) + 1;
    const msg = p.protocol.data(p.payload, clazz);
    const again = proto.serialize(msg, h.seq);
    check(Buffer.compare(again, p.buffer) === 0,
      `packet ${i} (${clazz.MSG_NAME}): node-mavlink serializes the decoded values to other bytes:\n  ours   ${p.buffer.toString('hex')}\n  theirs ${again.toString('hex')}`);
    if (h.msgid === 0) {
      check(msg.type === 18 && msg.autopilot === 8 && msg.systemStatus === 4 && msg.mavlinkVersion === 3,
        `HEARTBEAT fields ${JSON.stringify(msg)}`);
    } else if (h.msgid === 149) lts.push(msg);
    else if (h.msgid === 102) vpes.push(msg);
  });
  check(counts[0] >= 1, 'at least one HEARTBEAT');
  check(lts.length === withTarget, `${lts.length} LANDING_TARGET for ${withTarget} frames with the tag`);
  check(vpes.length === withTarget, `${vpes.length} VISION_POSITION_ESTIMATE for ${withTarget} frames with the tag`);

  let worst = { d: 0, ax: 0, ay: 0, pos: 0, q: 0, vpos: 0, vang: 0 };
  const matM = (a, b) => [0, 1, 2].flatMap((i) => [0, 1, 2].map((j) => a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j]));
  const T = (a) => [a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]];
  const Rbc = [0, -1, 0, 1, 0, 0, 0, 0, 1];  // camera down, image top forward
  const Rnt = [0, -1, 0, 1, 0, 0, 0, 0, 1];  // tag frame -> NED (north = printed up)
  lts.forEach((m, k) => {
    const f = byTime.get(String(m.timeUsec));
    if (!f) { check(false, `LANDING_TARGET ${k}: time_usec ${m.timeUsec} is no frame's capture time`); return; }
    const t = truthOf(f.frame, m.distance);
    if (!t) { check(false, `LANDING_TARGET for frame ${f.frame}, where the tag is not in view`); return; }
    const [x, y, z] = t.pose.t;
    const d = Math.hypot(x, y, z);
    const ed = Math.abs(m.distance - d) / d, eax = Math.abs(deg(m.angleX - Math.atan2(x, z))), eay = Math.abs(deg(m.angleY - Math.atan2(y, z)));
    const epos = Math.hypot(m.x - -y, m.y - x, m.z - z) / d;
    // q against R_body<-tag = Rbc R: the angle of the relative rotation
    const R = matM(Rbc, t.pose.R);
    const [qw, qx, qy, qz] = m.q;
    const Rq = [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw),
      2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw),
      2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)];
    const D = matM(T(R), Rq);
    const eq = deg(Math.acos(Math.min(1, Math.max(-1, (D[0] + D[4] + D[8] - 1) / 2))));
    worst = { ...worst, d: Math.max(worst.d, ed), ax: Math.max(worst.ax, eax), ay: Math.max(worst.ay, eay), pos: Math.max(worst.pos, epos), q: Math.max(worst.q, eq) };
    check(ed < 0.01, `frame ${f.frame}: distance ${m.distance} vs ${d}`);
    check(eax < 0.2 && eay < 0.2, `frame ${f.frame}: angles ${m.angleX}, ${m.angleY} vs ${Math.atan2(x, z)}, ${Math.atan2(y, z)}`);
    check(epos < 0.01, `frame ${f.frame}: body position ${m.x},${m.y},${m.z} vs ${-y},${x},${z}`);
    check(eq < 0.5, `frame ${f.frame}: q off by ${eq} degrees`);
    check(m.frame === 12 && m.positionValid === 1 && m.type === 3 && m.targetNum === 3,
      `frame ${f.frame}: frame ${m.frame} position_valid ${m.positionValid} type ${m.type} target_num ${m.targetNum}`);
  });
  vpes.forEach((m, k) => {
    const f = byTime.get(String(m.usec));
    const lt = f && f.mavlink.landing_target;
    const t = f && lt && truthOf(f.frame, lt.distance);
    if (!t) { check(false, `VISION_POSITION_ESTIMATE ${k}: usec ${m.usec} is no frame with the tag`); return; }
    const c = t.camera_pose.t;
    const ned = [-c[1], c[0], c[2]];
    const d = Math.hypot(...t.pose.t);
    const ep = Math.hypot(m.x - ned[0], m.y - ned[1], m.z - ned[2]) / d;
    const Rnb = matM(Rnt, matM(T(t.pose.R), T(Rbc)));
    const roll = Math.atan2(Rnb[7], Rnb[8]), pitch = -Math.asin(Rnb[6]), yaw = Math.atan2(Rnb[3], Rnb[0]);
    const wrap = (a) => Math.atan2(Math.sin(a), Math.cos(a));
    const ea = Math.max(Math.abs(deg(wrap(m.roll - roll))), Math.abs(deg(wrap(m.pitch - pitch))), Math.abs(deg(wrap(m.yaw - yaw))));
    worst = { ...worst, vpos: Math.max(worst.vpos, ep), vang: Math.max(worst.vang, ea) };
    check(ep < 0.01, `frame ${f.frame}: VPE position ${m.x},${m.y},${m.z} vs ${ned}`);
    check(ea < 0.5, `frame ${f.frame}: VPE attitude ${m.roll},${m.pitch},${m.yaw} vs ${roll},${pitch},${yaw}`);
    const diag = [0, 6, 11, 15, 18, 20].map((i) => m.covariance[i]);
    check(diag.every((v) => v > 0 && Number.isFinite(v)), `frame ${f.frame}: covariance diagonal ${diag}`);
    if (mode !== 'vm') check(m.resetCounter === (f.frame > 5 ? 1 : 0), `frame ${f.frame}: reset_counter ${m.resetCounter}`);
  });
  console.log(`mode ${mode}: ${packets.length} packets (${counts[0]} HEARTBEAT, ${counts[149]} LANDING_TARGET, ${counts[102]} VISION_POSITION_ESTIMATE); ` +
    `worst: distance ${(100 * worst.d).toFixed(3)} %, angle_x ${worst.ax.toFixed(4)} deg, angle_y ${worst.ay.toFixed(4)} deg, ` +
    `body position ${(100 * worst.pos).toFixed(3)} % of distance, q ${worst.q.toFixed(3)} deg; VPE position ${(100 * worst.vpos).toFixed(3)} %, attitude ${worst.vang.toFixed(3)} deg`);
  if (mode === 'vm') {
    sceneSeen.forEach((n, i) => check(n > 0, `scene ${i} never seen`));
    // latency: capture timestamp (time_usec) to the datagram's arrival, both CLOCK_MONOTONIC in the guest
    const lat = [];
    packets.forEach((p, i) => {
      if (p.header.msgid !== 149) return;
      const m = p.protocol.data(p.payload, REGISTRY[149]);
      lat.push((got.times[i] - Number(m.timeUsec)) / 1000);
    });
    lat.sort((a, b) => a - b);
    const stats = fs.readFileSync(jsonOut, 'utf8').trim().split('\n').map((l) => JSON.parse(l)).filter((o) => o.stats && o.stats.final)[0];
    if (lat.length) console.log(`latency capture->received (ms): min ${lat[0].toFixed(1)}, median ${lat[lat.length >> 1].toFixed(1)}, max ${lat[lat.length - 1].toFixed(1)} over ${lat.length} LANDING_TARGET`);
    if (stats) console.log(`zynqtag-track: ${stats.stats.processed} frames in ${stats.stats.seconds.toFixed(1)} s, ${stats.stats.fps.toFixed(2)} fps, dropped ${stats.stats.dropped}; backend ${stats.stats.backend.kind}; capture_send mean ${stats.stats.latency_ms.capture_send.mean.toFixed(1)} ms`);
  }
  console.log(`${passed} passed, ${failed} failed`);
  process.exit(failed ? 1 : 0);
})();
