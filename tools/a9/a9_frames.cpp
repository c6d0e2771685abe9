// zt-a9-frames: the frame loop the A9 cost model measures (tools/a9/model.py,
// docs/a9-model.md). Runs libzynqtag's detector and pose on 8-bit PGM frames
// the way the board would: with the CPU making the planes (--mode cpu) or on
// planes made elsewhere (--mode fpga: made here before the frames' marks, and
// declared as memory a device writes). Around each frame it makes the a9prof
// plugin's marker calls (tools/a9/a9mark.h); natively, or on a real kernel,
// those calls fail with ENOSYS and change nothing.
//
// Prints, per frame, the detector's stage times (under emulation: host time,
// which the model uses only to find each stage's clock calls) and the
// detections with their poses, so that the armhf and host builds can be
// compared line for line (--no-times drops the times).
#include <sys/syscall.h>
#include <unistd.h>

#include <array>
#include <cctype>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <zynqtag/camera.hpp>
#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/detector.hpp>
#include <zynqtag/error.hpp>
#include <zynqtag/image.hpp>
#include <zynqtag/pose.hpp>

#include "a9mark.h"

namespace {

const char* kUsage =
    "usage: zt-a9-frames [options] FRAME.pgm...\n"
    "  --mode cpu|fpga  cpu: detect(gray) makes the planes (default); fpga: the\n"
    "                   planes are made before each frame and read as a device's\n"
    "  --threads N      detector worker threads (default 1)\n"
    "  --streams N      1, or 2: two threads, each with its own detector, take\n"
    "                   alternate frames (two frames in flight)\n"
    "  --family NAME    tag family (default tag36h11)\n"
    "  --tag-size M     tag size for the pose, metres (default 0.1)\n"
    "  --vfov DEG       camera's vertical field of view for the pose (default 60)\n"
    "  --no-times       leave out the stage times (for comparing two builds)\n"
    "  --maps           print /proc/self/maps to stderr at the end (to place hot blocks)\n";

void mark(long op, unsigned long a = 0, unsigned long b = 0) {
    const int saved = errno;
    syscall(ZT_A9_MARK_NR, static_cast<unsigned long>(ZT_A9_MAGIC), op, a, b);
    errno = saved;
}

struct Frame {
    std::string name;
    zt::Image<uint8_t> gray;
    zt::PlaneSet planes;  // --mode fpga: made before the frames run, as the device would
};

struct Options {
    bool fpga;
    bool times;
    double tag_size, vfov;
};

void appendf(std::string& s, const char* fmt, ...) __attribute__((format(printf, 2, 3)));
void appendf(std::string& s, const char* fmt, ...) {
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    s += buf;
}

// One detector and the frames it takes: all of them, or every other one.
struct Stream {
    std::unique_ptr<zt::Detector> det;
    zt::CpuPlanes cpu;
    zt_blur_coefs coefs{};
    int first = 0, step = 1;
    std::string log;  // printed after the run, so two streams do not interleave

    void init(const std::string& family, int threads, int k, int n) {
        zt::DetectorParams p;
        p.threads = threads;
        det = std::make_unique<zt::Detector>(std::vector<std::string>{family}, p);
        coefs = zt::blur_coefs_for_sigma(p.sigma);
        first = k;
        step = n;
    }

    void run(const std::vector<Frame>& frames, const Options& o) {
        // every frame once, unmeasured: the detector sizes its buffers for the
        // busiest (as a camera stream's steady state; detect() then allocates nothing)
        for (size_t i = static_cast<size_t>(first); i < frames.size(); i += step)
            det->detect(frames[i].gray.view());
        for (size_t i = static_cast<size_t>(first); i < frames.size(); i += step) {
            const Frame& f = frames[i];
            const zt::GrayView g = f.gray.view();
            const zt::CameraModel cam =
                zt::CameraModel::from_vertical_fov(g.width, g.height, o.vfov);
            // the camera wrote the frame (and the device its planes): in no cache
            mark(ZT_A9_DMA_WRITE, reinterpret_cast<unsigned long>(f.gray.data()), f.gray.bytes());
            if (o.fpga) {
                mark(ZT_A9_DMA_WRITE, reinterpret_cast<unsigned long>(f.planes.mag.data()),
                     f.planes.mag.bytes());
                mark(ZT_A9_DMA_WRITE, reinterpret_cast<unsigned long>(f.planes.theta.data()),
                     f.planes.theta.bytes());
            }
            mark(ZT_A9_BEGIN, 1);
            const std::vector<zt::Detection>& dets =
                o.fpga ? det->detect(g, f.planes.in()) : det->detect(g);
            mark(ZT_A9_END, 1);
            appendf(log, "frame %s %dx%d mode %s threads %d detections %zu\n", f.name.c_str(),
                    g.width, g.height, o.fpga ? "fpga" : "cpu", det->params().threads, dets.size());
            if (o.times) {
                const zt::DetectorStats& st = det->stats();
                for (int s = 0; s < zt::DetectorStats::kStages; s++)
                    appendf(log, "stage %s %.6f\n", zt::DetectorStats::kStageNames[s],
                            st.stage_ms[s]);
            }
            mark(ZT_A9_BEGIN, 2);
            int n = 0;
            for (const zt::Detection& d : dets) {
                std::array<zt::Vec2, 4> c;
                for (int j = 0; j < 4; j++)
                    c[j] = {d.corners[j][0] - zt::kApriltagPixelOffset,
                            d.corners[j][1] - zt::kApriltagPixelOffset};
                try {
                    const zt::PoseResult r = zt::estimate_tag_pose(c, o.tag_size, cam);
                    appendf(log, "tag %s %d hamming %d center %.3f %.3f t %.4f %.4f %.4f\n",
                            d.family, d.id, d.hamming, d.center[0], d.center[1], r.best.pose.t[0],
                            r.best.pose.t[1], r.best.pose.t[2]);
                    n++;
                } catch (const zt::InvalidArgument& e) {
                    appendf(log, "tag %s %d hamming %d center %.3f %.3f no pose: %s\n", d.family,
                            d.id, d.hamming, d.center[0], d.center[1], e.what());
                }
            }
            mark(ZT_A9_END, 2);
            appendf(log, "poses %d\n", n);
        }
    }
};

// Binary PGM (P5, maxval 255), comments allowed in the header.
void read_pgm(const std::string& path, Frame& f) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw zt::IoError(path + ": cannot open");
    auto token = [&]() {
        std::string t;
        int c;
        while ((c = in.get()) != EOF) {
            if (c == '#') {
                while ((c = in.get()) != EOF && c != '\n') {
                }
                continue;
            }
            if (std::isspace(c)) {
                if (!t.empty())
                    break;
                continue;
            }
            t += static_cast<char>(c);
        }
        return t;
    };
    if (token() != "P5")
        throw zt::InvalidArgument(path + ": not a binary PGM (P5)");
    const int w = std::atoi(token().c_str()), h = std::atoi(token().c_str());
    const int maxval = std::atoi(token().c_str());
    if (w < 16 || h < 16 || w > 2048 || h > 2048 || maxval != 255)
        throw zt::InvalidArgument(path + ": want 8-bit gray, 16..2048 pixels a side");
    f.gray.resize(w, h);
    for (int y = 0; y < h; y++)
        if (!in.read(reinterpret_cast<char*>(f.gray.view().row(y)), w))
            throw zt::InvalidArgument(path + ": truncated");
    const auto slash = path.find_last_of('/');
    f.name = slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

int main(int argc, char** argv) {
    std::string mode = "cpu", family = "tag36h11";
    int threads = 1, streams = 1;
    double tag_size = 0.1, vfov = 60;
    bool times = true, maps = false;
    std::vector<std::string> paths;
    for (int i = 1; i < argc; i++) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "zt-a9-frames: %s needs a value\n%s", a.c_str(), kUsage);
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--mode")
            mode = value();
        else if (a == "--threads")
            threads = std::atoi(value().c_str());
        else if (a == "--streams")
            streams = std::atoi(value().c_str());
        else if (a == "--family")
            family = value();
        else if (a == "--tag-size")
            tag_size = std::atof(value().c_str());
        else if (a == "--vfov")
            vfov = std::atof(value().c_str());
        else if (a == "--no-times")
            times = false;
        else if (a == "--maps")
            maps = true;
        else if (a == "-h" || a == "--help") {
            std::fputs(kUsage, stdout);
            return 0;
        } else if (!a.empty() && a[0] == '-') {
            std::fprintf(stderr, "zt-a9-frames: unknown option %s\n%s", a.c_str(), kUsage);
            return 2;
        } else
            paths.push_back(a);
    }
    if (paths.empty() || (mode != "cpu" && mode != "fpga") || threads < 1 || threads > 8 ||
        streams < 1 || streams > 2) {
        std::fputs(kUsage, stderr);
        return 2;
    }
    try {
        std::vector<Frame> frames(paths.size());
        for (size_t i = 0; i < paths.size(); i++)
            read_pgm(paths[i], frames[i]);
        std::vector<Stream> st(static_cast<size_t>(streams));
        for (int k = 0; k < streams; k++)
            st[k].init(family, threads, k, streams);
        // every buffer a device writes, declared once (the streams share the list)
        mark(ZT_A9_RESET);
        for (Frame& f : frames) {
            if (mode == "fpga") {
                f.planes.resize(f.gray.width(), f.gray.height());
                st[0].cpu.compute(f.gray.view(), st[0].coefs, f.planes.out());
                mark(ZT_A9_DMA_REGION, reinterpret_cast<unsigned long>(f.planes.mag.data()),
                     f.planes.mag.bytes());
                mark(ZT_A9_DMA_REGION, reinterpret_cast<unsigned long>(f.planes.theta.data()),
                     f.planes.theta.bytes());
            }
            mark(ZT_A9_DMA_REGION, reinterpret_cast<unsigned long>(f.gray.data()), f.gray.bytes());
        }
        const Options o{mode == "fpga", times, tag_size, vfov};
        if (streams == 1) {
            st[0].run(frames, o);
        } else {
            std::vector<std::thread> th;
            for (int k = 0; k < streams; k++)
                th.emplace_back([&, k] { st[k].run(frames, o); });
            for (std::thread& t : th)
                t.join();
        }
        for (const Stream& s : st)
            std::fputs(s.log.c_str(), stdout);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "zt-a9-frames: %s\n", e.what());
        return 1;
    }
    if (maps) {
        std::ifstream m("/proc/self/maps");
        std::string line;
        while (std::getline(m, line))
            std::fprintf(stderr, "%s\n", line.c_str());
    }
    return 0;
}
