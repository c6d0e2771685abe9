// zynqtag-detect: AprilTag detection on images and videos, JSON Lines out.
//
//   zynqtag-detect --json --family tag36h11 scene.png clip.mp4
//
// One JSON object per image (per frame of a video) on stdout with --json,
// otherwise a short human-readable listing. Corners follow apriltag 3's order
// and pixel convention. A file that cannot be read is reported on stderr,
// the run goes on, and the exit status is 1.
#include <sys/stat.h>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <zynqtag/accel.hpp>
#include <zynqtag/detector.hpp>
#include <zynqtag/error.hpp>

#include "../common/json.hpp"

#include "pose_cli.hpp"

namespace {

const char* kUsage =
    "usage: zynqtag-detect [options] IMAGE|VIDEO...\n"
    "  --json              one JSON object per image / video frame on stdout (JSON Lines)\n"
    "  --family NAME       tag family, repeatable (default tag36h11); --family list prints them\n"
    "  --backend B         auto (default), cpu, v4l2 or v4l2=/dev/videoN: where the planes are "
    "made\n"
    "  --sigma S           blur sigma of the planes, pixels, 0..2 (default 0.8)\n"
    "  --threads N         worker threads of the detector (default 1)\n"
    "  --max-hamming N     bits the decoder may correct, 0..3 (default 2)\n"
    "  --draw DIR          write each image with quads, ids and corner order drawn (corner 0 red,\n"
    "                      1 green, 2 blue, 3 yellow) to DIR/NAME-tags.png\n"
    "  --debug DIR         write each stage's picture (edges, clusters, segments, quads) to DIR\n"
    "Images: PNG, JPEG, PGM (anything OpenCV reads); other files are opened as video.\n";

struct Options {
    bool json = false;
    std::vector<std::string> families;
    std::string backend = "auto";
    double sigma = 0.8;
    int threads = 1;
    int max_hamming = 2;
    std::string draw_dir, debug_dir;
    std::vector<std::string> inputs;
    zt::cli::PoseCli pose;  // --tag-size, --camera, --calib, --bundle (pose_cli.hpp)
};

using zt::tools::json_escape;

std::string base_name(const std::string& path) {
    const size_t s = path.find_last_of('/');
    std::string b = s == std::string::npos ? path : path.substr(s + 1);
    const size_t d = b.find_last_of('.');
    return d == std::string::npos || d == 0 ? b : b.substr(0, d);
}

bool is_image_name(const std::string& path) {
    const size_t d = path.find_last_of('.');
    if (d == std::string::npos)
        return false;
    std::string e = path.substr(d + 1);
    for (char& c : e)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    for (const char* k : {"png", "jpg", "jpeg", "pgm", "ppm", "pnm", "bmp", "tif", "tiff", "webp"})
        if (e == k)
            return true;
    return false;
}

// Planes source: the detector's own CPU backend, or an Accelerator (the
// FPGA through V4L2) reopened when the frame size changes.
class PlaneSource {
  public:
    explicit PlaneSource(const Options& o) : o_(o) {
        std::string b = o.backend;
        if (b == "cpu") {
            kind_ = zt::BackendKind::Cpu;
        } else if (b == "auto") {
            kind_ = zt::BackendKind::Auto;
        } else if (b == "v4l2" || b.rfind("v4l2=", 0) == 0) {
            kind_ = zt::BackendKind::V4l2;
            if (b.size() > 5)
                device_ = b.substr(5);
        } else {
            throw zt::InvalidArgument(
                "--backend: expected auto, cpu, v4l2 or v4l2=/dev/videoN, got '" + b + "'");
        }
        description_ = "cpu";
    }

    const std::vector<zt::Detection>& detect(zt::Detector& det, const zt::GrayView& g) {
        if (kind_ == zt::BackendKind::Cpu || cpu_fallback_)
            return det.detect(g);
        if (!acc_ || acc_->config().width != g.width || acc_->config().height != g.height) {
            acc_.reset();
            zt::AccelConfig c;
            c.backend = kind_;
            c.device = device_;
            c.width = g.width;
            c.height = g.height;
            c.sigma_centi = static_cast<int>(o_.sigma * 100 + 0.5);
            acc_ = zt::Accelerator::open(c);
            description_ = acc_->description();
            if (acc_->kind() == zt::BackendKind::Cpu) {
                // auto found no device, or the frame is larger than the FPGA
                // core takes: the detector's own (threaded) CPU planes are the
                // same bits, without a copy. Only the first is for good.
                acc_.reset();
                cpu_fallback_ = g.width <= ZT_MAX_WIDTH && g.height <= ZT_MAX_HEIGHT;
                return det.detect(g);
            }
        }
        out_ = acc_->process(g);
        const auto& r = det.detect(g, out_.planes());
        return r;
    }
    const std::string& description() const { return description_; }

  private:
    const Options& o_;
    zt::BackendKind kind_ = zt::BackendKind::Auto;
    std::string device_;
    std::unique_ptr<zt::Accelerator> acc_;
    zt::Output out_;
    bool cpu_fallback_ = false;
    std::string description_;
};

void print_json(const std::string& image, int frame, const cv::Mat& g, const std::string& backend,
                const zt::Detector& det, const std::vector<zt::Detection>& dets,
                const zt::cli::PoseCli& pose) {
    const zt::DetectorStats& s = det.stats();
    std::printf("{\"image\": \"%s\", ", json_escape(image).c_str());
    if (frame >= 0)
        std::printf("\"frame\": %d, ", frame);
    std::printf(
        "\"width\": %d, \"height\": %d, \"backend\": \"%s\", \"memory_mb\": %.1f, "
        "\"timing_ms\": {",
        g.cols, g.rows, json_escape(backend).c_str(), s.memory_bytes / 1048576.0);
    for (int k = 0; k < zt::DetectorStats::kStages; k++)
        std::printf("\"%s\": %.3f, ", zt::DetectorStats::kStageNames[k], s.stage_ms[k]);
    std::printf("\"total\": %.3f}, \"detections\": [", s.total_ms);
    for (size_t i = 0; i < dets.size(); i++) {
        const zt::Detection& d = dets[i];
        std::printf(
            "%s{\"family\": \"%s\", \"id\": %d, \"hamming\": %d, \"margin\": %.3f, "
            "\"center\": [%.4f, %.4f], \"corners\": [",
            i ? ", " : "", d.family, d.id, d.hamming, d.margin, d.center[0], d.center[1]);
        for (int k = 0; k < 4; k++)
            std::printf("%s[%.4f, %.4f]", k ? ", " : "", d.corners[k][0], d.corners[k][1]);
        std::printf("]%s}", pose.json(d, g.cols, g.rows).c_str());
    }
    std::printf("]%s}\n", pose.frame_json(dets, g.cols, g.rows).c_str());
    std::fflush(stdout);
}

void print_text(const std::string& image, int frame, const zt::Detector& det,
                const std::vector<zt::Detection>& dets, const cv::Mat& g,
                const zt::cli::PoseCli& pose) {
    std::printf("%s", image.c_str());
    if (frame >= 0)
        std::printf(" frame %d", frame);
    std::printf(": %zu tag(s), %.2f ms\n", dets.size(), det.stats().total_ms);
    for (const zt::Detection& d : dets) {
        std::printf("  %s id %d  hamming %d  margin %.1f  center (%.2f, %.2f)  corners", d.family,
                    d.id, d.hamming, d.margin, d.center[0], d.center[1]);
        for (int k = 0; k < 4; k++)
            std::printf(" (%.2f, %.2f)", d.corners[k][0], d.corners[k][1]);
        std::printf("\n%s", pose.text(d, g.cols, g.rows).c_str());
    }
}

void draw(const std::string& dir, const std::string& name, const cv::Mat& gray,
          const std::vector<zt::Detection>& dets, const zt::cli::PoseCli& pose) {
    cv::Mat im;
    cv::cvtColor(gray, im, cv::COLOR_GRAY2BGR);
    const int sh = 4;                    // fixed-point bits for sub-pixel drawing
    auto pt = [&](double x, double y) {  // apriltag pixel convention to OpenCV's
        return cv::Point(static_cast<int>((x - 0.5) * (1 << sh)),
                         static_cast<int>((y - 0.5) * (1 << sh)));
    };
    const cv::Scalar corner_col[4] = {{0, 0, 255}, {0, 255, 0}, {255, 0, 0}, {0, 255, 255}};
    for (const zt::Detection& d : dets) {
        for (int k = 0; k < 4; k++)
            cv::line(im, pt(d.corners[k][0], d.corners[k][1]),
                     pt(d.corners[(k + 1) & 3][0], d.corners[(k + 1) & 3][1]), {0, 200, 0}, 1,
                     cv::LINE_AA, sh);
        for (int k = 0; k < 4; k++)
            cv::circle(im, pt(d.corners[k][0], d.corners[k][1]), 3 << sh, corner_col[k], 1,
                       cv::LINE_AA, sh);
        const std::string label = std::string(d.family) + ":" + std::to_string(d.id);
        cv::putText(im, label,
                    cv::Point(static_cast<int>(d.center[0]) - 20, static_cast<int>(d.center[1])),
                    cv::FONT_HERSHEY_SIMPLEX, 0.45, {255, 0, 255}, 1, cv::LINE_AA);
    }
    pose.draw(im, dets);  // pose axes, when poses are on
    // NAME-tags.png: never the input's own name, so --draw . cannot overwrite it
    const std::string path = dir + "/" + name + "-tags.png";
    if (!cv::imwrite(path, im))
        throw zt::IoError(path + ": cannot write the picture");
}

void write_debug(const std::string& dir, const std::string& name, const zt::Detector& det) {
    for (const char* st : {"edges", "clusters", "segments", "quads"}) {
        const zt::GrayView v = det.debug_image(st);
        if (v.empty())
            continue;
        cv::Mat m(v.height, v.width, CV_8UC1, const_cast<uint8_t*>(v.data),
                  static_cast<size_t>(v.stride));
        const std::string path = dir + "/" + name + "-" + st + ".png";
        if (!cv::imwrite(path, m))
            throw zt::IoError(path + ": cannot write the picture");
    }
}

bool parse(int argc, char** argv, Options& o) {
    for (int i = 1; i < argc; i++) {
        const std::string a = argv[i];
        auto value = [&](const char* name) -> std::string {
            if (i + 1 >= argc)
                throw zt::InvalidArgument(std::string(name) + " needs a value");
            return argv[++i];
        };
        auto number = [&](const char* name, double lo, double hi) {
            const std::string v = value(name);
            char* end = nullptr;
            const double d = std::strtod(v.c_str(), &end);
            if (end == v.c_str() || *end != 0 || !(d >= lo && d <= hi))
                throw zt::InvalidArgument(std::string(name) + ": expected a number in " +
                                          std::to_string(lo) + ".." + std::to_string(hi) +
                                          ", got '" + v + "'");
            return d;
        };
        if (a == "--help" || a == "-h") {
            std::fputs(kUsage, stdout);
            std::fputs(zt::cli::PoseCli::usage(), stdout);
            return false;
        } else if (a == "--json") {
            o.json = true;
        } else if (a == "--family") {
            const std::string f = value("--family");
            if (f == "list") {
                for (const std::string& n : zt::family_names())
                    std::printf("%s\n", n.c_str());
                return false;
            }
            o.families.push_back(f);
        } else if (a == "--backend") {
            o.backend = value("--backend");
        } else if (a == "--sigma") {
            o.sigma = number("--sigma", 0, 2);
        } else if (a == "--threads") {
            o.threads = static_cast<int>(number("--threads", 1, 64));
        } else if (a == "--max-hamming") {
            o.max_hamming = static_cast<int>(number("--max-hamming", 0, 3));
        } else if (a == "--draw") {
            o.draw_dir = value("--draw");
        } else if (a == "--debug") {
            o.debug_dir = value("--debug");
        } else if (o.pose.parse_option(argc, argv, i)) {
            // a pose option (pose_cli.hpp)
        } else if (a.size() > 1 && a[0] == '-') {
            throw zt::InvalidArgument("unknown option '" + a + "' (see --help)");
        } else {
            o.inputs.push_back(a);
        }
    }
    if (o.families.empty())
        o.families.push_back("tag36h11");
    o.pose.finish();
    if (o.inputs.empty())
        throw zt::InvalidArgument("no input files (see --help)");
    return true;
}

void make_dir(const std::string& d) {
    if (d.empty())
        return;
    if (::mkdir(d.c_str(), 0777) != 0 && errno != EEXIST)
        throw zt::IoError(d + ": mkdir: " + std::strerror(errno), errno);
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    try {
        if (!parse(argc, argv, o))
            return 0;
        make_dir(o.draw_dir);
        make_dir(o.debug_dir);
    } catch (const zt::Error& e) {
        std::fprintf(stderr, "zynqtag-detect: %s\n", e.what());
        return 2;
    }
    std::unique_ptr<zt::Detector> det;
    std::unique_ptr<PlaneSource> src;
    try {
        zt::DetectorParams p;
        p.sigma = o.sigma;
        p.threads = o.threads;
        p.max_hamming = o.max_hamming;
        p.debug = !o.debug_dir.empty();
        det = std::make_unique<zt::Detector>(o.families, p);
        src = std::make_unique<PlaneSource>(o);
    } catch (const zt::Error& e) {
        std::fprintf(stderr, "zynqtag-detect: %s\n", e.what());
        return 2;
    }
    int failed = 0;
    auto one = [&](const std::string& name, int frame, const cv::Mat& gray) {
        const zt::GrayView g{gray.data, gray.cols, gray.rows,
                             static_cast<std::ptrdiff_t>(gray.step)};
        const std::vector<zt::Detection>& dets = src->detect(*det, g);
        if (o.json)
            print_json(name, frame, gray, src->description(), *det, dets, o.pose);
        else
            print_text(name, frame, *det, dets, gray, o.pose);
        std::string out = base_name(name);
        if (frame >= 0)
            out += "-" + std::to_string(frame);
        if (!o.draw_dir.empty())
            draw(o.draw_dir, out, gray, dets, o.pose);
        if (!o.debug_dir.empty())
            write_debug(o.debug_dir, out, *det);
    };
    for (const std::string& path : o.inputs) {
        try {
            struct stat st;
            if (::stat(path.c_str(), &st) != 0)
                throw zt::IoError(path + ": " + std::strerror(errno), errno);
            cv::Mat gray;
            if (is_image_name(path))
                gray = cv::imread(path, cv::IMREAD_GRAYSCALE);
            if (!gray.empty()) {
                one(path, -1, gray);
                continue;
            }
            cv::VideoCapture cap(path);
            if (!cap.isOpened())
                throw zt::IoError(path + ": not an image or video OpenCV can read");
            const double total = cap.get(cv::CAP_PROP_FRAME_COUNT);
            cv::Mat frame;
            int n = 0;
            while (cap.read(frame)) {
                if (frame.channels() == 1)
                    gray = frame;
                else
                    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
                if (!gray.isContinuous())
                    gray = gray.clone();
                one(path, n, gray);
                n++;
                if (total > 0) {
                    const int pct = static_cast<int>(100.0 * n / total);
                    std::fprintf(stderr, "\r%s: [%-40.*s] %3d%% %d/%d", path.c_str(),
                                 pct * 40 / 100, "########################################", pct, n,
                                 static_cast<int>(total));
                } else {
                    std::fprintf(stderr, "\r%s: frame %d", path.c_str(), n);
                }
            }
            std::fprintf(stderr, "\n");
            if (n == 0)
                throw zt::IoError(path + ": no frames could be decoded");
        } catch (const std::exception& e) {
            std::fprintf(stderr, "zynqtag-detect: %s\n", e.what());
            failed++;
        }
    }
    return failed ? 1 : 0;
}
