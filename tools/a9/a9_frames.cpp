// zt-a9-frames: the frame loop the A9 cost model measures (tools/a9/model.py,
// docs/a9-model.md). Runs libzynqtag's detector and pose on 8-bit PGM frames
// the way the board would: with the CPU making the planes (--mode cpu) or on
// planes made elsewhere (--mode fpga: made here before the frame's marks, and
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
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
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
    "  --family NAME    tag family (default tag36h11)\n"
    "  --tag-size M     tag size for the pose, metres (default 0.1)\n"
    "  --vfov DEG       camera's vertical field of view for the pose (default 60)\n"
    "  --no-times       leave out the stage times (for comparing two builds)\n";

void mark(long op, unsigned long a = 0, unsigned long b = 0) {
    const int saved = errno;
    syscall(ZT_A9_MARK_NR, static_cast<unsigned long>(ZT_A9_MAGIC), op, a, b);
    errno = saved;
}

struct Frame {
    std::string name;
    zt::Image<uint8_t> gray;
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
    int threads = 1;
    double tag_size = 0.1, vfov = 60;
    bool times = true;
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
        else if (a == "--family")
            family = value();
        else if (a == "--tag-size")
            tag_size = std::atof(value().c_str());
        else if (a == "--vfov")
            vfov = std::atof(value().c_str());
        else if (a == "--no-times")
            times = false;
        else if (a == "-h" || a == "--help") {
            std::fputs(kUsage, stdout);
            return 0;
        } else if (!a.empty() && a[0] == '-') {
            std::fprintf(stderr, "zt-a9-frames: unknown option %s\n%s", a.c_str(), kUsage);
            return 2;
        } else
            paths.push_back(a);
    }
    if (paths.empty() || (mode != "cpu" && mode != "fpga") || threads < 1 || threads > 8) {
        std::fputs(kUsage, stderr);
        return 2;
    }
    try {
        std::vector<Frame> frames(paths.size());
        for (size_t i = 0; i < paths.size(); i++)
            read_pgm(paths[i], frames[i]);
        zt::DetectorParams p;
        p.threads = threads;
        zt::Detector det({family}, p);
        zt::CpuPlanes cpu;
        zt::PlaneSet planes;
        const zt_blur_coefs k = zt::blur_coefs_for_sigma(p.sigma);

        // one unmeasured frame first: the detector sizes its buffers
        det.detect(frames[0].gray.view());
        for (const Frame& f : frames) {
            const zt::GrayView g = f.gray.view();
            const zt::CameraModel cam = zt::CameraModel::from_vertical_fov(g.width, g.height, vfov);
            mark(ZT_A9_RESET);
            if (mode == "fpga") {
                planes.resize(g.width, g.height);
                cpu.compute(g, k, planes.out());
                mark(ZT_A9_DMA_REGION, reinterpret_cast<unsigned long>(planes.mag.data()),
                     planes.mag.bytes());
                mark(ZT_A9_DMA_REGION, reinterpret_cast<unsigned long>(planes.theta.data()),
                     planes.theta.bytes());
            }
            // the camera wrote the frame (and the device its planes): not in any cache
            mark(ZT_A9_DMA_REGION, reinterpret_cast<unsigned long>(f.gray.data()), f.gray.bytes());
            mark(ZT_A9_DMA_WRITE);
            mark(ZT_A9_BEGIN, 1);
            const std::vector<zt::Detection>& dets =
                mode == "fpga" ? det.detect(g, planes.in()) : det.detect(g);
            mark(ZT_A9_END, 1);
            std::printf("frame %s %dx%d mode %s threads %d detections %zu\n", f.name.c_str(),
                        g.width, g.height, mode.c_str(), threads, dets.size());
            if (times) {
                const zt::DetectorStats& st = det.stats();
                for (int s = 0; s < zt::DetectorStats::kStages; s++)
                    std::printf("stage %s %.6f\n", zt::DetectorStats::kStageNames[s],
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
                    const zt::PoseResult r = zt::estimate_tag_pose(c, tag_size, cam);
                    std::printf("tag %s %d hamming %d center %.3f %.3f t %.4f %.4f %.4f\n",
                                d.family, d.id, d.hamming, d.center[0], d.center[1],
                                r.best.pose.t[0], r.best.pose.t[1], r.best.pose.t[2]);
                    n++;
                } catch (const zt::InvalidArgument& e) {
                    std::printf("tag %s %d hamming %d center %.3f %.3f no pose: %s\n", d.family,
                                d.id, d.hamming, d.center[0], d.center[1], e.what());
                }
            }
            mark(ZT_A9_END, 2);
            std::printf("poses %d\n", n);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "zt-a9-frames: %s\n", e.what());
        return 1;
    }
    return 0;
}
