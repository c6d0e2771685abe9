// C simulation testbench of the HLS core (hls/zt_core.cpp): runs the top
// function on real frames and compares every output byte with the CPU
// reference, zt::planes_reference, bit for bit.
//
// Frames: AprilTag scenes (drawn here from libapriltag's tag bitmaps, and in
// perspective by the project's renderer, tools/render), each proven to be one
// by libapriltag detecting its tags; random images, border-hostile patterns, odd
// sizes, the smallest (16x16) and largest (2048x2048) frame, non-trivial
// strides, every combination of plane-enable bits, several blur sigmas and
// arbitrary valid coefficient sets, and invalid arguments the core must
// refuse without touching memory.
//
// Memory checks around every output plane (filled with a canary first):
//  - each line's pixels equal the reference;
//  - the unused tail of each line's last beat is zero (the core writes whole
//    beats);
//  - the bytes between the beat-rounded line and the stride, and guard beats
//    before and after the plane, still hold the canary;
//  - a disabled plane, and every plane of a refused frame, is untouched.
//
// Usage: zt_core_tb [--quick] [--threaded] [--fifo-depth N] [--pragmas FILE]
//                   [--only SUBSTR] [--skip SUBSTR] [--list]
//   --quick  small frames only, for C/RTL co-simulation: every plane fits the
//            m_axi depth of ZT_HLS_COSIM_DEPTH_BEATS beats, every buffer is at
//            least that large, and no pointer is null.
//   --threaded    run every DATAFLOW process in its own thread over FIFOs as
//                 deep as the STREAM pragmas of hls/zt_core.cpp say (read from
//                 --pragmas FILE, by default the source this was built from):
//                 a frame that completes proves those depths deadlock-free.
//   --fifo-depth N  threaded, with every FIFO N deep instead.
// Exit status 0 only if every selected case passed and at least one ran.
#include <apriltag.h>
#include <tag36h11.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <zynqtag/pixel.h>
#include <zynqtag/regs.h>

// The CMake build links the project's renderer (tools/render, which needs
// OpenCV); Vitis HLS's own csim (run_hls.tcl) builds without it.
#ifndef ZT_TB_RENDER
#define ZT_TB_RENDER 0
#endif
// C++14 like the core: the C++17 reference and renderer are behind the bridge.
#include "tb_bridge.hpp"
#include "zt_core.hpp"

#if __cplusplus > 201402L && !defined(ZT_TB_ALLOW_CXX17)
#error "the testbench is C++14, as Vitis HLS's csim compiles it: build it with -std=c++14"
#endif

namespace {

template <class T>
T clamp_to(T v, T lo, T hi) {
    return v < lo ? lo : hi < v ? hi : v;
}

// The threaded DATAFLOW mode exists only with the project's stand-ins.
#if ZT_HLS_STANDINS
void zt_sim_threaded(bool on) {
    zt_sim::config().threaded = on;
}
void zt_sim_forced_depth(std::size_t d) {
    zt_sim::config().forced_depth = d;
}
bool zt_sim_is_threaded() {
    return zt_sim::config().threaded;
}
bool zt_sim_forced() {
    return zt_sim::config().forced_depth != 0;
}
void zt_sim_set_depths(const std::map<std::string, std::size_t>& d) {
    zt_sim::config().depths = d;
}
#else
void zt_sim_threaded(bool) {
    throw std::runtime_error("--threaded needs the project's stand-ins");
}
void zt_sim_forced_depth(std::size_t) {
    zt_sim_threaded(true);
}
bool zt_sim_is_threaded() {
    return false;
}
bool zt_sim_forced() {
    return false;
}
void zt_sim_set_depths(const std::map<std::string, std::size_t>&) {}
#endif

// ---------------------------------------------------------------------------
// Deterministic random numbers (xorshift64*), identical on every host.
// ---------------------------------------------------------------------------
class Rng {
  public:
    explicit Rng(uint64_t seed) : s_(seed * 0x9e3779b97f4a7c15ull + 1) {}
    uint64_t next() {
        s_ ^= s_ >> 12;
        s_ ^= s_ << 25;
        s_ ^= s_ >> 27;
        return s_ * 0x2545f4914f6cdd1dull;
    }
    uint32_t below(uint32_t n) { return static_cast<uint32_t>(next() % n); }

  private:
    uint64_t s_;
};

// ---------------------------------------------------------------------------
// Frames
// ---------------------------------------------------------------------------
struct Frame {
    int width = 0;
    int height = 0;
    std::vector<uint8_t> px;  // width * height, tightly packed
    uint8_t& at(int x, int y) {
        return px[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                  static_cast<std::size_t>(x)];
    }
};

Frame make_frame(int w, int h) {
    Frame f;
    f.width = w;
    f.height = h;
    f.px.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
    return f;
}

Frame random_frame(int w, int h, uint64_t seed) {
    Frame f = make_frame(w, h);
    Rng rng(seed);
    for (auto& p : f.px)
        p = static_cast<uint8_t>(rng.next() >> 56);
    return f;
}

enum class Pattern { kZero, kFull, kChecker, kStripesV, kStripesH, kImpulses, kRamp };

Frame pattern_frame(int w, int h, Pattern p) {
    Frame f = make_frame(w, h);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            int v = 0;
            switch (p) {
                case Pattern::kZero:
                    v = 0;
                    break;
                case Pattern::kFull:
                    v = 255;
                    break;
                case Pattern::kChecker:
                    v = ((x + y) & 1) ? 255 : 0;
                    break;
                case Pattern::kStripesV:
                    v = (x & 1) ? 255 : 0;
                    break;
                case Pattern::kStripesH:
                    v = (y & 1) ? 255 : 0;
                    break;
                // bright single pixels on every border and corner and inside
                case Pattern::kImpulses:
                    v = ((x == 0 || x == w - 1 || x == w / 2) &&
                         (y == 0 || y == h - 1 || y == h / 3))
                            ? 255
                            : 0;
                    break;
                case Pattern::kRamp:
                    v = (x * 7 + y * 3) & 255;
                    break;
            }
            f.at(x, y) = static_cast<uint8_t>(v);
        }
    }
    return f;
}

// The tag36h11 bitmaps, from libapriltag (apriltag_to_image), black = 0.
class TagBitmaps {
  public:
    TagBitmaps() : family_(tag36h11_create()) {
        if (family_ == nullptr)
            throw std::runtime_error("libapriltag: tag36h11_create() failed");
    }
    ~TagBitmaps() { tag36h11_destroy(family_); }
    TagBitmaps(const TagBitmaps&) = delete;
    TagBitmaps& operator=(const TagBitmaps&) = delete;

    apriltag_family_t* family() const { return family_; }

    // The tag's cells (total_width x total_width, white border included).
    std::vector<uint8_t> cells(int id, int* size) const {
        image_u8_t* im = apriltag_to_image(family_, id);
        if (im == nullptr || im->width != family_->total_width || im->height != im->width)
            throw std::runtime_error("libapriltag: apriltag_to_image(tag36h11, " +
                                     std::to_string(id) + ") gave no usable bitmap");
        std::vector<uint8_t> c(static_cast<std::size_t>(im->width * im->height));
        uint32_t black = 0, white = 0;
        for (int y = 0; y < im->height; ++y) {
            for (int x = 0; x < im->width; ++x) {
                const uint8_t v = im->buf[y * im->stride + x];
                c[static_cast<std::size_t>(y * im->width + x)] = v;
                black += v == 0;
                white += v == 255;
            }
        }
        *size = im->width;
        // Debian's libapriltag does not export image_u8_destroy(); its body:
        std::free(im->buf);
        std::free(im);
        if (black == 0 || white == 0 || black + white != c.size())
            throw std::runtime_error("libapriltag: tag " + std::to_string(id) +
                                     " bitmap is not black and white");
        return c;
    }

  private:
    apriltag_family_t* family_;
};

// An AprilTag scene: a shaded, textured, noisy background with one upright tag
// and one rotated tag, both antialiased (4x4 supersampling), so the planes see
// straight edges at 0 and 90 degrees, oblique edges and corners.
Frame scene_frame(const TagBitmaps& tags, int w, int h, uint64_t seed, int* ids) {
    Frame f = make_frame(w, h);
    Rng rng(seed);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const double shade =
                95.0 + 70.0 * y / h + 20.0 * std::sin(x * 0.05) * std::cos(y * 0.031);
            f.at(x, y) = static_cast<uint8_t>(clamp_to(shade, 0.0, 255.0));
        }
    }
    struct Placement {
        int id;
        double cx, cy, size, angle;
    };
    const Placement place[2] = {
        {3, w * 0.28, h * 0.5, std::min(w, h) * 0.45, 0.0},
        {17, w * 0.72, h * 0.45, std::min(w, h) * 0.38, 0.45},
    };
    for (int t = 0; t < 2; ++t) {
        const Placement& p = place[t];
        ids[t] = p.id;
        int n = 0;
        const std::vector<uint8_t> cells = tags.cells(p.id, &n);
        const double cs = std::cos(p.angle), sn = std::sin(p.angle), half = p.size / 2;
        const int r = static_cast<int>(std::ceil(half * 1.5));
        for (int y = std::max(0, static_cast<int>(p.cy) - r);
             y < std::min(h, static_cast<int>(p.cy) + r); ++y) {
            for (int x = std::max(0, static_cast<int>(p.cx) - r);
                 x < std::min(w, static_cast<int>(p.cx) + r); ++x) {
                int inside = 0, sum = 0;
                for (int sy = 0; sy < 4; ++sy) {
                    for (int sx = 0; sx < 4; ++sx) {
                        const double dx = x + (sx + 0.5) / 4 - p.cx;
                        const double dy = y + (sy + 0.5) / 4 - p.cy;
                        // into the tag's frame, 0..1 across
                        const double u = (cs * dx + sn * dy + half) / p.size;
                        const double v = (-sn * dx + cs * dy + half) / p.size;
                        if (u < 0 || u >= 1 || v < 0 || v >= 1)
                            continue;
                        const int cx = static_cast<int>(u * n), cy = static_cast<int>(v * n);
                        ++inside;
                        sum += cells[static_cast<std::size_t>(cy * n + cx)] ? 225 : 22;
                    }
                }
                if (inside > 0)
                    f.at(x, y) = static_cast<uint8_t>((sum + f.at(x, y) * (16 - inside) + 8) / 16);
            }
        }
    }
    for (auto& px : f.px)
        px = static_cast<uint8_t>(clamp_to(int{px} + static_cast<int>(rng.below(9)) - 4, 0, 255));
    return f;
}

// Proof that a scene is what it claims: libapriltag's own detector finds every
// tag placed in it.
void check_scene_detects(const TagBitmaps& tags, Frame& f, const std::vector<int>& ids) {
    apriltag_detector_t* td = apriltag_detector_create();
    if (td == nullptr)
        throw std::runtime_error("libapriltag: apriltag_detector_create() failed");
    apriltag_detector_add_family(td, tags.family());
    td->nthreads = 1;
    image_u8_t im = {f.width, f.height, f.width, f.px.data()};
    zarray_t* dets = apriltag_detector_detect(td, &im);
    std::vector<int> found;
    for (int i = 0; i < zarray_size(dets); ++i) {
        apriltag_detection_t* d = nullptr;
        zarray_get(dets, i, &d);
        found.push_back(d->id);
    }
    apriltag_detections_destroy(dets);
    apriltag_detector_remove_family(td, tags.family());
    apriltag_detector_destroy(td);
    for (int id : ids) {
        if (std::find(found.begin(), found.end(), id) == found.end())
            throw std::runtime_error(
                "scene " + std::to_string(f.width) + "x" + std::to_string(f.height) +
                ": libapriltag does not detect tag " + std::to_string(id) + " in it");
    }
}

#if ZT_TB_RENDER
Frame rendered_frame(int w, int h, std::vector<int>* ids) {
    Frame f = make_frame(w, h);
    f.px = zt_tb_render(w, h, ids);
    return f;
}
#endif

// ---------------------------------------------------------------------------
// Memory: 64-bit beat buffers with guard beats and a canary byte.
// ---------------------------------------------------------------------------
constexpr std::size_t kGuardBeats = 4;

// In C/RTL co-simulation (--quick) Vitis copies `depth` beats of every m_axi
// argument into the RTL memory model and back, whatever the frame's size: each
// buffer then holds at least ZT_HLS_COSIM_DEPTH_BEATS beats from the core's
// pointer (the part past the plane is checked like a guard).
std::size_t g_min_beats = 0;

// One master's memory: the core gets its start as bus address 0 (the m_axi
// ports have offset=off) and the plane's bus address, kGuardBeats beats in
// (plus `misalign` bytes, for the cases the core must refuse).
class BeatBuffer {
  public:
    BeatBuffer(std::size_t bytes, uint8_t canary)
        : beats_(std::max((bytes + 7) / 8 + 2 * kGuardBeats, g_min_beats)),
          bytes_(bytes),
          canary_(canary) {
        std::memset(raw(), canary, beats_.size() * 8);
    }
    zt_beat_t* bus() { return beats_.data(); }         // what the core gets: address 0
    uint32_t addr() const { return kGuardBeats * 8; }  // the plane's bus address
    unsigned char* data() { return raw() + kGuardBeats * 8; }
    std::size_t bytes() const { return bytes_; }
    std::size_t total_bytes() const { return beats_.size() * 8; }
    uint8_t canary() const { return canary_; }
    unsigned char* raw() { return reinterpret_cast<unsigned char*>(beats_.data()); }
    std::size_t beats() const { return (bytes_ + 7) / 8; }

  private:
    std::vector<zt_beat_t> beats_;
    std::size_t bytes_;
    uint8_t canary_;
};

// ---------------------------------------------------------------------------
// A case: one call of the core and its checks.
// ---------------------------------------------------------------------------
struct Case {
    std::string name;
    std::function<Frame()> frame;
    uint32_t src_stride = 0, blur_stride = 0, mag_stride = 0, theta_stride = 0;  // 0: minimum
    uint32_t planes = ZT_REG_PLANES_ALL;
    zt_blur_coefs k{};
    bool expect_refused = false;  // the core must not touch memory
    bool null_disabled = false;   // pass nullptr and address 0 for disabled planes
    // Bytes added to each plane's bus address (src, blur, mag, theta).
    uint32_t misalign[4] = {0, 0, 0, 0};
    int width = 0, height = 0;  // for refused cases (no frame needed)
    bool quick = true;          // small enough for co-simulation
};

uint32_t line_bytes(int w, int bpp) {
    return zt_core_line_bytes(static_cast<uint32_t>(w), static_cast<uint32_t>(bpp));
}

zt_blur_coefs coefs_for_centi(uint32_t centi) {
    zt_blur_coefs k{};
    zt_blur_coefs_from_sigma(centi, &k);
    return k;
}

uint32_t coef01(const zt_blur_coefs& k) {
    return uint32_t{k.c[0]} | uint32_t{k.c[1]} << ZT_REG_COEF_HI_SHIFT;
}
uint32_t coef23(const zt_blur_coefs& k) {
    return uint32_t{k.c[2]} | uint32_t{k.c[3]} << ZT_REG_COEF_HI_SHIFT;
}

struct Failures {
    std::vector<std::string> lines;
    std::size_t count = 0;
    void add(const std::string& s) {
        ++count;
        if (lines.size() < 8)
            lines.push_back(s);
    }
};

uint32_t read_le(const unsigned char* p, int bpp) {
    return bpp == 1 ? p[0] : static_cast<uint32_t>(p[0] | p[1] << 8);
}

// Compares one enabled output plane with the reference and checks the bytes
// around it; or, for a plane that must be untouched, checks every byte.
void check_plane(const char* plane, BeatBuffer& buf, bool written, int w, int h, uint32_t stride,
                 int bpp, const unsigned char* ref, std::size_t ref_stride, Failures& fail) {
    const uint8_t canary = buf.canary();
    const unsigned char* all = buf.raw();
    if (!written) {
        for (std::size_t i = 0; i < buf.total_bytes(); ++i) {
            if (all[i] != canary) {
                fail.add(std::string(plane) + ": byte " + std::to_string(i) +
                         " of a plane the core must not touch was written");
                return;
            }
        }
        return;
    }
    for (std::size_t i = 0; i < kGuardBeats * 8; ++i) {
        if (all[i] != canary)
            fail.add(std::string(plane) + ": guard byte " + std::to_string(i) +
                     " before the plane was written");
    }
    const std::size_t end = kGuardBeats * 8 + buf.beats() * 8;
    for (std::size_t i = end; i < buf.total_bytes(); ++i) {
        if (all[i] != canary)
            fail.add(std::string(plane) + ": guard byte " + std::to_string(i - end) +
                     " after the plane was written");
    }
    const uint32_t used = static_cast<uint32_t>(w * bpp), rounded = line_bytes(w, bpp);
    for (int y = 0; y < h; ++y) {
        const unsigned char* row = buf.data() + static_cast<std::size_t>(y) * stride;
        const unsigned char* rref = ref + static_cast<std::size_t>(y) * ref_stride;
        for (int x = 0; x < w; ++x) {
            const uint32_t got = read_le(row + x * bpp, bpp), want = read_le(rref + x * bpp, bpp);
            if (got != want)
                fail.add(std::string(plane) + " (" + std::to_string(x) + "," + std::to_string(y) +
                         "): core " + std::to_string(got) + ", reference " + std::to_string(want));
        }
        for (uint32_t b = used; b < rounded; ++b) {
            if (row[b] != 0)
                fail.add(std::string(plane) + " line " + std::to_string(y) + ": tail byte " +
                         std::to_string(b) + " of the last beat is " + std::to_string(row[b]) +
                         ", not 0");
        }
        for (uint32_t b = rounded; b < stride; ++b) {
            if (row[b] != canary) {
                fail.add(std::string(plane) + " line " + std::to_string(y) + ": padding byte " +
                         std::to_string(b) + " past the last beat was written");
                break;
            }
        }
    }
}

std::string hex32(uint32_t v) {
    char b[16];
    std::snprintf(b, sizeof b, "0x%08x", v);
    return b;
}

// Runs one case; returns true if it passed.
bool run_case(const Case& c) {
    Frame f;
    if (c.frame)
        f = c.frame();
    const int w = c.frame ? f.width : c.width, h = c.frame ? f.height : c.height;
    if (!c.frame)
        f = random_frame(clamp_to(w, 1, 4096), clamp_to(h, 1, 4096), 99);
    const uint32_t src_stride = c.src_stride ? c.src_stride : line_bytes(w, 1);
    const uint32_t blur_stride = c.blur_stride ? c.blur_stride : line_bytes(w, 1);
    const uint32_t mag_stride = c.mag_stride ? c.mag_stride : line_bytes(w, 2);
    const uint32_t theta_stride = c.theta_stride ? c.theta_stride : line_bytes(w, 2);
    const std::size_t hh = static_cast<std::size_t>(std::max(h, 0));

    // Input, with its stride padding filled with noise the core must ignore.
    BeatBuffer src(static_cast<std::size_t>(src_stride) * hh, 0x3c);
    {
        Rng rng(7);
        for (std::size_t i = 0; i < src.bytes(); ++i)
            src.data()[i] = static_cast<uint8_t>(rng.next() >> 56);
        for (int y = 0; y < f.height && y < h; ++y)
            std::memcpy(
                src.data() + static_cast<std::size_t>(y) * src_stride,
                f.px.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(f.width),
                static_cast<std::size_t>(std::min(f.width, static_cast<int>(src_stride))));
    }
    const std::vector<unsigned char> src_before(src.raw(), src.raw() + src.total_bytes());
    BeatBuffer blur(static_cast<std::size_t>(blur_stride) * hh, 0xc3);
    BeatBuffer mag(static_cast<std::size_t>(mag_stride) * hh, 0x5a);
    BeatBuffer theta(static_cast<std::size_t>(theta_stride) * hh, 0x96);
    const std::size_t depth = ZT_HLS_COSIM_DEPTH_BEATS - 2 * kGuardBeats;
    if (c.quick && (src.beats() > depth || blur.beats() > depth || mag.beats() > depth ||
                    theta.beats() > depth)) {
        std::printf("FAIL %s: marked quick but a buffer exceeds the co-simulation depth\n",
                    c.name.c_str());
        return false;
    }

    const bool blur_on = c.planes & ZT_REG_PLANES_BLUR, mag_on = c.planes & ZT_REG_PLANES_MAG,
               theta_on = c.planes & ZT_REG_PLANES_THETA;
    uint32_t ident = 0, version = 0;
    const bool blur_null = c.null_disabled && !blur_on, mag_null = c.null_disabled && !mag_on,
               theta_null = c.null_disabled && !theta_on;
    zt_core(static_cast<uint32_t>(w), static_cast<uint32_t>(h), src_stride, blur_stride, mag_stride,
            theta_stride, coef01(c.k), coef23(c.k), c.planes, src.addr() + c.misalign[0],
            blur_null ? 0 : blur.addr() + c.misalign[1], mag_null ? 0 : mag.addr() + c.misalign[2],
            theta_null ? 0 : theta.addr() + c.misalign[3], src.bus(),
            blur_null ? nullptr : blur.bus(), mag_null ? nullptr : mag.bus(),
            theta_null ? nullptr : theta.bus(), &ident, &version);

    Failures fail;
#if ZT_HLS_STANDINS
    if (zt_sim::empty_reads() != 0)
        fail.add(std::to_string(zt_sim::empty_reads()) +
                 " read(s) of an empty stream (a producer wrote fewer elements than its "
                 "consumer reads)");
    zt_sim::reset_empty_reads();
#endif
    // Every run, refused or not, presents the identification registers.
    if (ident != ZT_IDENT_VALUE)
        fail.add("IDENT reads " + hex32(ident) + ", not " + hex32(ZT_IDENT_VALUE));
    if (version != ZT_VERSION_VALUE)
        fail.add("VERSION reads " + hex32(version) + ", not " + hex32(ZT_VERSION_VALUE));
    if (std::memcmp(src_before.data(), src.raw(), src.total_bytes()) != 0)
        fail.add("the source buffer was modified");
    if (c.expect_refused) {
        check_plane("blur", blur, false, w, h, blur_stride, 1, nullptr, 0, fail);
        check_plane("mag", mag, false, w, h, mag_stride, 2, nullptr, 0, fail);
        check_plane("theta", theta, false, w, h, theta_stride, 2, nullptr, 0, fail);
    } else {
        std::vector<uint8_t> ref_blur;
        std::vector<uint16_t> ref_mag, ref_theta;
        zt_tb_reference(src.data(), w, h, static_cast<std::ptrdiff_t>(src_stride), c.k, &ref_blur,
                        &ref_mag, &ref_theta);
        const std::size_t row = static_cast<std::size_t>(w);
        check_plane("blur", blur, blur_on, w, h, blur_stride, 1, ref_blur.data(), row, fail);
        check_plane("mag", mag, mag_on, w, h, mag_stride, 2,
                    reinterpret_cast<const unsigned char*>(ref_mag.data()), 2 * row, fail);
        check_plane("theta", theta, theta_on, w, h, theta_stride, 2,
                    reinterpret_cast<const unsigned char*>(ref_theta.data()), 2 * row, fail);
    }
    if (fail.count == 0) {
        const char* what = c.expect_refused                      ? "refused, memory untouched"
                           : (c.planes & ZT_REG_PLANES_ALL) == 0 ? "no plane enabled, untouched"
                           : (c.planes & ZT_REG_PLANES_ALL) == ZT_REG_PLANES_ALL
                               ? "bit-exact"
                               : "bit-exact, disabled planes untouched";
        std::printf("ok   %-40s %4dx%-4d planes=%#x %s\n", c.name.c_str(), w, h, c.planes, what);
        return true;
    }
    std::printf("FAIL %-40s %4dx%-4d planes=%#x: %zu problem(s)\n", c.name.c_str(), w, h, c.planes,
                fail.count);
    for (const auto& l : fail.lines)
        std::printf("       %s\n", l.c_str());
    return false;
}

// ---------------------------------------------------------------------------
// The cases
// ---------------------------------------------------------------------------
std::vector<Case> all_cases(const TagBitmaps& tags) {
    std::vector<Case> cases;
    const zt_blur_coefs k08 = coefs_for_centi(ZT_SIGMA_DEFAULT_CENTI);
    auto add = [&](Case c) { cases.push_back(std::move(c)); };

    auto scene = [&tags](int w, int h, uint64_t seed) {
        return [&tags, w, h, seed]() {
            int ids[2];
            Frame f = scene_frame(tags, w, h, seed, ids);
            check_scene_detects(tags, f, {ids[0], ids[1]});
            return f;
        };
    };

    // The AprilTag scene at the main size, minimal and generous strides.
    {
        Case c;
        c.name = "scene 640x480 sigma 0.8";
        c.frame = scene(640, 480, 1);
        c.k = k08;
        add(c);
        c.name = "scene 640x480 strided";
        c.src_stride = 1024;
        c.blur_stride = 648;
        c.mag_stride = 1320;
        c.theta_stride = 2048;
        add(c);
    }
#if ZT_TB_RENDER
    // The project renderer's perspective scene, default sigma and a strong blur.
    for (uint32_t centi : {80u, 200u}) {
        Case c;
        c.name = "render 640x480 perspective sigma " + std::string(centi == 80 ? "0.80" : "2.00");
        c.frame = [&tags]() {
            std::vector<int> ids;
            Frame f = rendered_frame(640, 480, &ids);
            check_scene_detects(tags, f, ids);
            return f;
        };
        c.k = coefs_for_centi(centi);
        c.src_stride = 704;
        c.quick = false;
        add(c);
    }
#else
    std::printf("note: the perspective render cases are not built (ZT_TB_RENDER=0)\n");
#endif
    // Sigmas on a smaller scene: no blur, the extremes, and between.
    for (uint32_t centi : {0u, 50u, 100u, 137u, 200u}) {
        Case c;
        c.name = "scene 320x240 sigma " + std::to_string(centi / 100) + "." +
                 std::to_string(centi % 100 / 10) + std::to_string(centi % 10);
        c.frame = scene(320, 240, 2 + centi);
        c.k = coefs_for_centi(centi);
        c.quick = centi == 100;  // one scene in co-simulation is enough (~79k cycles each)
        add(c);
    }
    // Random images at odd and extreme sizes, with random padded strides.
    {
        const int sizes[][2] = {{16, 16},   {17, 16},   {16, 17},   {23, 19},   {31, 29},
                                {64, 16},   {97, 61},   {100, 100}, {255, 257}, {641, 479},
                                {1023, 33}, {2048, 16}, {16, 2048}, {333, 1}};
        Rng rng(42);
        int i = 0;
        for (const auto& s : sizes) {
            if (s[1] < ZT_MIN_HEIGHT)
                continue;
            Case c;
            c.name = "random " + std::to_string(s[0]) + "x" + std::to_string(s[1]);
            const int w = s[0], h = s[1];
            const uint64_t seed = 1000 + static_cast<uint64_t>(i++);
            c.frame = [w, h, seed]() { return random_frame(w, h, seed); };
            c.k = coefs_for_centi(rng.below(ZT_SIGMA_MAX_CENTI + 1));
            c.src_stride = line_bytes(w, 1) + 8 * rng.below(5);
            c.blur_stride = line_bytes(w, 1) + 8 * rng.below(5);
            c.mag_stride = line_bytes(w, 2) + 8 * rng.below(5);
            c.theta_stride = line_bytes(w, 2) + 8 * rng.below(5);
            c.quick = w * h <= 100 * 100;
            add(c);
        }
    }
    // Patterns that stress the borders and the extreme gradients.
    {
        const struct {
            const char* name;
            Pattern p;
        } pats[] = {{"zero", Pattern::kZero},          {"full", Pattern::kFull},
                    {"checker", Pattern::kChecker},    {"stripes-v", Pattern::kStripesV},
                    {"stripes-h", Pattern::kStripesH}, {"impulses", Pattern::kImpulses},
                    {"ramp", Pattern::kRamp}};
        for (const auto& pt : pats) {
            for (uint32_t centi : {0u, 80u}) {
                Case c;
                c.name = std::string("pattern ") + pt.name + " sigma " + (centi ? "0.80" : "0.00");
                const Pattern p = pt.p;
                c.frame = [p]() { return pattern_frame(37, 21, p); };
                c.k = coefs_for_centi(centi);
                add(c);
            }
        }
    }
    // Arbitrary valid coefficient sets (not from a sigma), incl. one-sided ones
    // and the boundary set with the smallest centre tap (64, 480, 0, 0).
    {
        Rng rng(5);
        for (int i = 0; i < 6; ++i) {
            zt_blur_coefs k{};
            uint32_t left = (ZT_COEF_ONE - ZT_COEF_CENTRE_MIN) / 2;
            for (int t = 1; t <= 3; ++t) {
                const uint32_t v = i == 4   ? (t == 1 ? left : 0)
                                   : i == 5 ? (t < 3 ? 0 : rng.below(left + 1))
                                            : rng.below(left + 1);
                k.c[t] = static_cast<uint16_t>(v);
                left -= k.c[t];
            }
            k.c[0] = static_cast<uint16_t>(ZT_COEF_ONE - 2 * (k.c[1] + k.c[2] + k.c[3]));
            Case c;
            c.name = "coefs " + std::to_string(k.c[0]) + "/" + std::to_string(k.c[1]) + "/" +
                     std::to_string(k.c[2]) + "/" + std::to_string(k.c[3]);
            const uint64_t seed = 300 + static_cast<uint64_t>(i);
            c.frame = [seed]() { return random_frame(45, 27, seed); };
            c.k = k;
            add(c);
        }
    }
    // Every combination of plane-enable bits, with canaries; disabled planes
    // passed as real buffers (must stay untouched) and as null pointers.
    for (uint32_t planes = 0; planes <= 0xf; ++planes) {
        for (int null_disabled = 0; null_disabled < 2; ++null_disabled) {
            if (planes > ZT_REG_PLANES_ALL && null_disabled)
                continue;
            Case c;
            c.name = "planes " + std::to_string(planes) + (null_disabled ? " null" : " canary");
            if (planes > ZT_REG_PLANES_ALL)
                c.name += " (bit 3 ignored)";
            c.frame = [planes]() { return random_frame(53, 17, 500 + planes); };
            c.k = k08;
            c.planes = planes > ZT_REG_PLANES_ALL ? planes | 0xfffffff0u : planes;
            c.src_stride = 64;
            c.blur_stride = 72;
            c.mag_stride = 120;
            c.theta_stride = 136;
            c.null_disabled = null_disabled != 0;
            c.quick = !c.null_disabled;  // co-simulation copies every m_axi buffer: no nulls
            add(c);
        }
    }
    // Frames the core must refuse without touching memory.
    {
        auto refuse = [&](const std::string& name, int w, int h, uint32_t ss, uint32_t bs,
                          uint32_t ms, uint32_t ts, uint32_t planes, zt_blur_coefs k) {
            Case c;
            c.name = "refuse " + name;
            c.width = w;
            c.height = h;
            c.src_stride = ss;
            c.blur_stride = bs;
            c.mag_stride = ms;
            c.theta_stride = ts;
            c.planes = planes;
            c.k = k;
            c.expect_refused = true;
            add(c);
        };
        const uint32_t all = ZT_REG_PLANES_ALL;
        refuse("width 15", 15, 20, 0, 0, 0, 0, all, k08);
        refuse("width 2049", 2049, 16, 0, 0, 0, 0, all, k08);
        refuse("height 15", 20, 15, 0, 0, 0, 0, all, k08);
        refuse("height 2049", 16, 2049, 0, 0, 0, 0, all, k08);
        refuse("src stride < line", 33, 16, 32, 0, 0, 0, all, k08);
        refuse("src stride not 8-aligned", 30, 16, 36, 0, 0, 0, all, k08);
        refuse("blur stride < beats", 33, 16, 0, 33, 0, 0, all, k08);
        refuse("mag stride < beats", 30, 16, 0, 0, 56, 0, all, k08);
        refuse("theta stride not 8-aligned", 30, 16, 0, 0, 0, 68, all, k08);
        zt_blur_coefs bad = k08;
        bad.c[0] = static_cast<uint16_t>(bad.c[0] - 1);
        refuse("coef gain 1023/1024", 32, 16, 0, 0, 0, 0, all, bad);
        bad.c[0] = static_cast<uint16_t>(bad.c[0] + 2);
        refuse("coef gain 1025/1024", 32, 16, 0, 0, 0, 0, all, bad);
        zt_blur_coefs wrap{};
        wrap.c[0] = 0;
        wrap.c[1] = 0x8000;  // gain far above 1: the 14-bit pass values would overflow
        wrap.c[2] = 0x8000;
        wrap.c[3] = 0x8200;
        refuse("coef huge", 32, 16, 0, 0, 0, 0, all, wrap);
        // unit gain, but outside the datapath's range (pixel.h, zt_blur_coefs_valid)
        zt_blur_coefs side512{};
        side512.c[1] = 512;  // c0 = 0; 512 << 6 would wrap int16
        refuse("coef side tap 512", 32, 16, 0, 0, 0, 0, all, side512);
        zt_blur_coefs centre62{};
        centre62.c[0] = ZT_COEF_CENTRE_MIN - 2;
        centre62.c[1] = (ZT_COEF_ONE - centre62.c[0]) / 2;
        refuse("coef centre below minimum", 32, 16, 0, 0, 0, 0, all, centre62);
    }
    // Plane addresses that are not whole beats: refused, whichever plane; the
    // address of a disabled plane is ignored.
    {
        const char* names[4] = {"src", "blur", "mag", "theta"};
        const uint32_t offsets[4] = {4, 1, 2, 6};
        for (int p = 0; p < 4; ++p) {
            Case c;
            c.name = std::string("refuse ") + names[p] + " address +" + std::to_string(offsets[p]) +
                     " (not 8-aligned)";
            c.width = 40;
            c.height = 16;
            c.k = k08;
            c.misalign[p] = offsets[p];
            c.expect_refused = true;
            add(c);
        }
        Case c;
        c.name = "refuse every address 4-aligned only";
        c.width = 40;
        c.height = 16;
        c.k = k08;
        for (auto& m : c.misalign)
            m = 4;
        c.expect_refused = true;
        add(c);
        Case d;
        d.name = "unaligned address of a disabled plane";
        d.frame = []() { return random_frame(40, 16, 78); };
        d.k = k08;
        d.planes = ZT_REG_PLANES_BLUR | ZT_REG_PLANES_MAG;
        d.misalign[3] = 3;
        add(d);
    }
    // A stride the mag plane does not need while it is disabled: accepted.
    {
        Case c;
        c.name = "small stride of a disabled plane";
        c.frame = []() { return random_frame(30, 16, 77); };
        c.k = k08;
        c.planes = ZT_REG_PLANES_BLUR | ZT_REG_PLANES_THETA;
        c.mag_stride = 8;
        add(c);
    }
    // The largest frame, last (the slowest case).
    {
        Case c;
        c.name = "max scene 2048x2048";
        c.frame = scene(2048, 2048, 9);
        c.k = k08;
        c.src_stride = 2048 + 64;
        c.mag_stride = 4096 + 8;
        c.quick = false;
        add(c);
        c.name = "max random 2048x2048";
        c.frame = []() { return random_frame(2048, 2048, 11); };
        c.src_stride = 0;
        c.mag_stride = 0;
        c.k = coefs_for_centi(150);
        add(c);
    }
    // Keep the non-quick flag honest for every other large case.
    for (auto& c : cases) {
        if (c.name.rfind("scene 640", 0) == 0)
            c.quick = false;
    }
    return cases;
}

// The STREAM pragmas' depths, by stream name.
std::map<std::string, std::size_t> stream_depths(const std::string& path) {
    std::ifstream f(path);
    if (!f)
        throw std::runtime_error("cannot read " + path + " for its STREAM pragmas");
    std::stringstream ss;
    ss << f.rdbuf();
    const std::string src = ss.str();
    const std::regex re(
        "#pragma\\s+HLS\\s+STREAM\\s+variable\\s*=\\s*(\\w+)\\s+depth\\s*=\\s*(\\d+)");
    std::map<std::string, std::size_t> depths;
    for (auto it = std::sregex_iterator(src.begin(), src.end(), re); it != std::sregex_iterator();
         ++it)
        depths[(*it)[1]] = std::stoul((*it)[2]);
    if (depths.empty())
        throw std::runtime_error(path + " has no STREAM pragma");
    return depths;
}

}  // namespace

int main(int argc, char** argv) {
    bool quick = false, list = false;
    std::vector<std::string> only, skip;
#ifdef ZT_HLS_SOURCE
    std::string pragmas = ZT_HLS_SOURCE;
#else
    std::string pragmas;
#endif
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--quick") {
            quick = true;
            g_min_beats = ZT_HLS_COSIM_DEPTH_BEATS;
        } else if (a == "--list") {
            list = true;
        } else if (a == "--threaded") {
            zt_sim_threaded(true);
        } else if (a == "--fifo-depth" && i + 1 < argc) {
            zt_sim_threaded(true);
            zt_sim_forced_depth(std::stoul(argv[++i]));
        } else if (a == "--pragmas" && i + 1 < argc) {
            pragmas = argv[++i];
        } else if ((a == "--only" || a == "--skip") && i + 1 < argc) {
            (a == "--only" ? only : skip).push_back(argv[++i]);
        } else {
            std::fprintf(stderr,
                         "usage: %s [--quick] [--threaded] [--fifo-depth N] [--pragmas FILE] "
                         "[--only SUBSTR] [--skip SUBSTR] [--list]\n",
                         argv[0]);
            return 2;
        }
    }
    try {
        if (zt_sim_is_threaded()) {
            if (pragmas.empty())
                throw std::runtime_error("--threaded needs --pragmas hls/zt_core.cpp");
            zt_sim_set_depths(stream_depths(pragmas));
            std::printf("threaded DATAFLOW: FIFO depths from %s%s\n", pragmas.c_str(),
                        zt_sim_forced() ? " overridden by --fifo-depth" : "");
        }
        TagBitmaps tags;
        const std::vector<Case> cases = all_cases(tags);
        int run = 0, failed = 0;
        for (const Case& c : cases) {
            auto has = [&c](const std::string& s) { return c.name.find(s) != std::string::npos; };
            if (quick && !c.quick)
                continue;
            if (!only.empty() && std::none_of(only.begin(), only.end(), has))
                continue;
            if (std::any_of(skip.begin(), skip.end(), has))
                continue;
            if (list) {
                std::printf("%s\n", c.name.c_str());
                continue;
            }
            ++run;
            try {
                failed += run_case(c) ? 0 : 1;
            } catch (const std::exception& e) {
                std::printf("FAIL %s: %s\n", c.name.c_str(), e.what());
                ++failed;
            }
        }
        if (list)
            return 0;
        std::printf("zt_core csim: %d case(s), %d passed, %d failed\n", run, run - failed, failed);
        if (run == 0) {
            std::printf("FAIL: no case selected\n");
            return 1;
        }
        return failed == 0 ? 0 : 1;
    } catch (const std::exception& e) {
        std::printf("FAIL: %s\n", e.what());
        return 1;
    }
}
