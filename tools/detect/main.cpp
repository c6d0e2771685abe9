// zynqtag-detect: AprilTag detection on images, videos and live input, JSON Lines out.
//
//   zynqtag-detect --json --family tag36h11 scene.png clip.mp4
//   zynqtag-detect --json /dev/video0
//   zynqtag-detect --json 'videotestsrc num-buffers=10 ! videoconvert ! appsink'
//   zynqtag-detect --json 'frames/img_%04d.png'
//   ffmpeg -i clip.mp4 -f image2pipe -c:v pgm - | zynqtag-detect --json -
//
// One JSON object per image (per frame of a video) on stdout with --json,
// otherwise a short human-readable listing. Corners follow apriltag 3's order
// and pixel convention. An input that cannot be read is reported on stderr
// (one line naming it), the run goes on, and the exit status is 1.
#include <sys/stat.h>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <zynqtag/accel.hpp>
#include <zynqtag/camera_source.hpp>
#include <zynqtag/detector.hpp>
#include <zynqtag/error.hpp>

#include "cli.hpp"
#include "media.hpp"
#include "output.hpp"
#include "pgm_stream.hpp"
#include "pose_cli.hpp"

namespace {

using zt::tools::Json;

constexpr const char* kProg = "zynqtag-detect";

struct Options {
    bool json = false;
    std::vector<std::string> families;
    std::string backend = "auto";
    double sigma = 0.8;
    int threads = 1;
    int decimate = 1;
    int max_hamming = 2;
    long max_frames = 0;  // 0: all
    std::string capture_size = "640x480";
    std::string draw_dir, debug_dir;
    std::vector<std::string> inputs;
    zt::cli::PoseCli pose;  // --tag-size, --camera, --calib, --bundle (pose_cli.hpp)
};

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
    g_stop = 1;
}

std::string base_name(const std::string& path) {
    if (path == "-")
        return "stdin";
    const size_t s = path.find_last_of('/');
    std::string b = s == std::string::npos ? path : path.substr(s + 1);
    const size_t d = b.find_last_of('.');
    b = d == std::string::npos || d == 0 ? b : b.substr(0, d);
    for (char& c : b)  // a pipeline or a pattern as a file name
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.'))
            c = '_';
    return b.substr(0, 64);
}

// What an input argument is (docs/cli.md).
enum class InputKind { Stdin, Device, Pipeline, Sequence, File };

InputKind input_kind(const std::string& s) {
    if (s == "-")
        return InputKind::Stdin;
    if (s.rfind("/dev/video", 0) == 0)
        return InputKind::Device;
    if (s.find('!') != std::string::npos)
        return InputKind::Pipeline;
    struct stat st;
    if (s.find('%') != std::string::npos && ::stat(s.c_str(), &st) != 0)
        return InputKind::Sequence;
    return InputKind::File;
}

// Planes source: the detector's own CPU backend, or an Accelerator (the
// FPGA through V4L2) reopened when the frame size changes.
class PlaneSource {
  public:
    explicit PlaneSource(const Options& o) : o_(o) {
        const std::string& b = o.backend;
        if (b == "cpu") {
            kind_ = zt::BackendKind::Cpu;
        } else if (b == "auto") {
            kind_ = zt::BackendKind::Auto;
        } else if (b == "v4l2" || b.rfind("v4l2=", 0) == 0) {
            kind_ = zt::BackendKind::V4l2;
            if (b.size() > 5)
                device_ = b.substr(5);
        } else {
            throw zt::tools::UsageError(
                "--backend: expected auto, cpu, v4l2 or v4l2=/dev/videoN, got '" + b + "'");
        }
        backend_ = zt::tools::backend_json("cpu", "", "");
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
            const bool cpu = acc_->kind() == zt::BackendKind::Cpu;
            backend_ =
                zt::tools::backend_json(cpu ? "cpu" : "v4l2", acc_->device(), acc_->reason());
            if (cpu) {
                // auto found no device, or the frame is larger than the FPGA
                // core takes: the detector's own (threaded) CPU planes are the
                // same bits, without a copy. Only the first is for good.
                acc_.reset();
                cpu_fallback_ = g.width <= ZT_MAX_WIDTH && g.height <= ZT_MAX_HEIGHT;
                return det.detect(g);
            }
        }
        out_ = acc_->process(g);
        return det.detect(g, out_.planes());
    }
    const Json& backend() const { return backend_; }
    std::string text() const {
        std::string t = backend_["kind"].get<std::string>();
        if (backend_["device"].is_string())
            t += " " + backend_["device"].get<std::string>();
        return t;
    }

  private:
    const Options& o_;
    zt::BackendKind kind_ = zt::BackendKind::Auto;
    std::string device_;
    std::unique_ptr<zt::Accelerator> acc_;
    zt::Output out_;
    bool cpu_fallback_ = false;
    Json backend_;
};

Json corners_json(const double (&c)[4][2]) {
    Json a = Json::array();
    for (int k = 0; k < 4; k++)
        a.push_back({zt::tools::rounded(c[k][0], 4), zt::tools::rounded(c[k][1], 4)});
    return a;
}

void print_json(const std::string& image, long frame, int width, int height, const PlaneSource& src,
                const zt::Detector& det, const std::vector<zt::Detection>& dets,
                const zt::cli::PoseCli& pose) {
    const zt::DetectorStats& s = det.stats();
    Json rec;
    rec["schema"] = zt::tools::kJsonSchema;
    rec["image"] = image;
    if (frame >= 0)
        rec["frame"] = frame;
    rec["width"] = width;
    rec["height"] = height;
    rec["backend"] = src.backend();
    rec["memory_mb"] = zt::tools::rounded(s.memory_bytes / 1048576.0, 1);
    Json timing;
    for (int k = 0; k < zt::DetectorStats::kStages; k++)
        timing[zt::DetectorStats::kStageNames[k]] = zt::tools::rounded(s.stage_ms[k], 3);
    timing["total"] = zt::tools::rounded(s.total_ms, 3);
    rec["timing_ms"] = timing;
    Json counts;
    counts["edges"] = s.edges;
    counts["clusters"] = s.clusters;
    counts["segments"] = s.segments;
    counts["quads"] = s.quads;
    rec["counts"] = counts;
    Json list = Json::array();
    for (const zt::Detection& d : dets) {
        Json j;
        j["family"] = d.family;
        j["id"] = d.id;
        j["hamming"] = d.hamming;
        j["margin"] = zt::tools::rounded(d.margin, 3);
        j["center"] = {zt::tools::rounded(d.center[0], 4), zt::tools::rounded(d.center[1], 4)};
        j["corners"] = corners_json(d.corners);
        pose.json(j, d, width, height);
        list.push_back(std::move(j));
    }
    rec["detections"] = std::move(list);
    pose.frame_json(rec, dets, width, height);
    zt::tools::print_line(rec);
}

void print_text(const std::string& image, long frame, const zt::Detector& det,
                const std::vector<zt::Detection>& dets, int width, int height,
                const zt::cli::PoseCli& pose) {
    using zt::tools::format_number;
    std::printf("%s", image.c_str());
    if (frame >= 0)
        std::printf(" frame %ld", frame);
    std::printf(": %zu tag(s), %.2f ms\n", dets.size(), det.stats().total_ms);
    for (const zt::Detection& d : dets) {
        std::printf("  %s id %d  hamming %d  margin %.1f  center (%.2f, %.2f)  corners", d.family,
                    d.id, d.hamming, d.margin, d.center[0], d.center[1]);
        for (int k = 0; k < 4; k++)
            std::printf(" (%.2f, %.2f)", d.corners[k][0], d.corners[k][1]);
        std::printf("\n%s", pose.text(d, width, height).c_str());
    }
    std::fflush(stdout);
}

// Text with a dark outline, readable on any background.
void outlined_text(cv::Mat& im, const std::string& s, cv::Point at, double scale,
                   const cv::Scalar& col) {
    cv::putText(im, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, {0, 0, 0}, 3, cv::LINE_AA);
    cv::putText(im, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, col, 1, cv::LINE_AA);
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
    }
    pose.draw(im, dets);  // pose axes, when poses are on
    // Labels last, beside each tag (right of its corners, left when that
    // leaves the picture), so they cover neither its border nor its axes.
    for (const zt::Detection& d : dets) {
        std::string label = std::string(d.family) + ":" + std::to_string(d.id);
        if (const auto dist = pose.distance(d, gray.cols, gray.rows)) {
            char b[32];
            std::snprintf(b, sizeof b, " %.2f m", *dist);
            label += b;
        }
        double x0 = 1e9, x1 = -1e9, y0 = 1e9;
        for (int k = 0; k < 4; k++) {
            x0 = std::min(x0, d.corners[k][0]);
            x1 = std::max(x1, d.corners[k][0]);
            y0 = std::min(y0, d.corners[k][1]);
        }
        const double scale = 0.45;
        int base = 0;
        const cv::Size ts = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, scale, 3, &base);
        int x = static_cast<int>(x1) + 6;
        if (x + ts.width > im.cols)
            x = static_cast<int>(x0) - 6 - ts.width;
        x = std::max(0, std::min(x, im.cols - ts.width));
        const int y =
            std::max(ts.height + 1, std::min(static_cast<int>(y0) + ts.height, im.rows - 2));
        outlined_text(im, label, {x, y}, scale, {255, 0, 255});
    }
    // NAME-tags.png: never the input's own name, so --draw . cannot overwrite it
    const std::string path = dir + "/" + name + "-tags.png";
    if (!cv::imwrite(path, im))
        throw zt::IoError(path + ": cannot write the picture");
}

// The clusters picture in colour: the detector marks each cluster's pixels
// with a level hashed from its id, and each level gets its own colour here
// (hue stepped by the golden angle, so near levels are far apart), the same
// on every run; 0 (no cluster) stays black.
cv::Mat cluster_colours(const cv::Mat& levels) {
    cv::Vec3b lut[256];
    lut[0] = {0, 0, 0};
    for (int v = 1; v < 256; ++v) {
        cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar((v * 111) % 180, 160 + (v * 37) % 96, 255)), bgr;
        cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
        lut[v] = bgr.at<cv::Vec3b>(0, 0);
    }
    cv::Mat out(levels.size(), CV_8UC3);
    for (int y = 0; y < levels.rows; ++y)
        for (int x = 0; x < levels.cols; ++x)
            out.at<cv::Vec3b>(y, x) = lut[levels.at<uchar>(y, x)];
    return out;
}

void write_debug(const std::string& dir, const std::string& name, const zt::Detector& det) {
    for (const std::string st : {"edges", "clusters", "segments", "quads"}) {
        const zt::GrayView v = det.debug_image(st);
        if (v.empty())
            continue;
        const cv::Mat m(v.height, v.width, CV_8UC1, const_cast<uint8_t*>(v.data),
                        static_cast<size_t>(v.stride));
        const std::string path = dir + "/" + name + "-" + st + ".png";
        if (!cv::imwrite(path, st == "clusters" ? cluster_colours(m) : m))
            throw zt::IoError(path + ": cannot write the picture");
    }
}

cv::Mat to_gray(const cv::Mat& frame) {
    cv::Mat gray;
    if (frame.channels() == 1)
        gray = frame;
    else if (frame.channels() == 4)
        cv::cvtColor(frame, gray, cv::COLOR_BGRA2GRAY);
    else
        cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    if (gray.depth() != CV_8U)
        gray.convertTo(gray, CV_8U, gray.depth() == CV_16U ? 1.0 / 256 : 1.0);
    if (!gray.isContinuous())
        gray = gray.clone();
    return gray;
}

// Frames of a cv::VideoCapture (a file, a pipeline, a sequence). Returns the frame count.
long read_capture(cv::VideoCapture& cap, const std::string& name, const Options& o,
                  const std::function<void(long, const cv::Mat&)>& one) {
    const double total = cap.get(cv::CAP_PROP_FRAME_COUNT);
    zt::tools::Progress progress(name);
    cv::Mat frame;
    long n = 0;
    while (!g_stop && (o.max_frames <= 0 || n < o.max_frames)) {
        bool ok;
        {
            zt::tools::StderrSilencer quiet;  // FFmpeg's own lines on damaged frames
            ok = cap.read(frame);
        }
        if (!ok || frame.empty())
            break;
        one(n, to_gray(frame));
        n++;
        progress.update(n, total > 0 ? static_cast<long>(total) : 0);
    }
    return n;
}

long read_stdin(const Options& o, const std::function<void(long, const cv::Mat&)>& one) {
    zt::tools::PgmStream in(stdin, "stdin");
    cv::Mat gray;
    long n = 0;
    while (!g_stop && (o.max_frames <= 0 || n < o.max_frames) && in.next(gray)) {
        one(n, gray);
        n++;
    }
    return n;
}

long read_device(const std::string& dev, const Options& o,
                 const std::function<void(long, const cv::Mat&)>& one) {
    zt::CaptureConfig c;
    c.device = dev;
    std::sscanf(o.capture_size.c_str(), "%dx%d", &c.width, &c.height);
    zt::CaptureSource cam(c);
    cam.start();
    long n = 0;
    while (!g_stop && (o.max_frames <= 0 || n < o.max_frames)) {
        const auto f = cam.dequeue();
        if (!f)
            throw zt::Timeout(dev + ": no frame within " + std::to_string(c.timeout_ms) + " ms");
        const zt::GrayView& l = f->luma;
        const cv::Mat gray(l.height, l.width, CV_8UC1, const_cast<uint8_t*>(l.data),
                           static_cast<size_t>(l.stride));
        try {
            one(n, gray.isContinuous() ? gray : gray.clone());
        } catch (...) {
            cam.requeue(*f);
            throw;
        }
        cam.requeue(*f);
        n++;
    }
    cam.stop();
    return n;
}

int run(Options& o) {
    if (o.families.empty())
        o.families.push_back("tag36h11");
    o.pose.finish(o.families.front());
    zt::tools::make_dirs(o.draw_dir);
    zt::tools::make_dirs(o.debug_dir);
    zt::DetectorParams p;
    p.sigma = o.sigma;
    p.threads = o.threads;
    p.decimate = o.decimate;
    p.max_hamming = o.max_hamming;
    p.debug = !o.debug_dir.empty();
    std::unique_ptr<zt::Detector> det;
    try {
        det = std::make_unique<zt::Detector>(o.families, p);
    } catch (const zt::InvalidArgument& e) {
        throw zt::tools::UsageError(std::string("--family: ") + e.what());
    }
    PlaneSource src(o);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);

    int failed = 0;
    for (const std::string& path : o.inputs) {
        const std::string name = path == "-" ? "stdin" : path;
        auto one = [&](long frame, const cv::Mat& gray) {
            o.pose.check_frame(gray.cols, gray.rows);
            const zt::GrayView g{gray.data, gray.cols, gray.rows,
                                 static_cast<std::ptrdiff_t>(gray.step)};
            const std::vector<zt::Detection>& dets = src.detect(*det, g);
            if (o.json)
                print_json(name, frame, gray.cols, gray.rows, src, *det, dets, o.pose);
            else
                print_text(name, frame, *det, dets, gray.cols, gray.rows, o.pose);
            std::string out = base_name(path);
            if (frame >= 0)
                out += "-" + std::to_string(frame);
            if (!o.draw_dir.empty())
                draw(o.draw_dir, out, gray, dets, o.pose);
            if (!o.debug_dir.empty())
                write_debug(o.debug_dir, out, *det);
        };
        try {
            long n = 0;
            switch (input_kind(path)) {
                case InputKind::Stdin:
                    n = read_stdin(o, one);
                    if (n == 0)
                        throw zt::IoError("stdin: no PGM frame");
                    break;
                case InputKind::Device:
                    n = read_device(path, o, one);
                    break;
                case InputKind::Pipeline: {
                    cv::VideoCapture cap;
                    {
                        zt::tools::StderrSilencer quiet;
                        cap.open(path, cv::CAP_GSTREAMER);
                    }
                    if (!cap.isOpened())
                        throw zt::IoError(
                            "the GStreamer pipeline does not start (it must end in appsink; "
                            "try it with gst-launch-1.0)");
                    n = read_capture(cap, name, o, one);
                    break;
                }
                case InputKind::Sequence: {
                    cv::VideoCapture cap;
                    {
                        zt::tools::StderrSilencer quiet;
                        cap.open(path, cv::CAP_IMAGES);
                    }
                    if (!cap.isOpened())
                        throw zt::IoError(path + ": no file of the image sequence exists");
                    n = read_capture(cap, name, o, one);
                    if (n == 0)
                        throw zt::IoError(path + ": no picture of the sequence could be read");
                    break;
                }
                case InputKind::File: {
                    struct stat st;
                    if (::stat(path.c_str(), &st) != 0)
                        throw zt::IoError(path + ": " + std::strerror(errno), errno);
                    if (S_ISDIR(st.st_mode))
                        throw zt::IoError(path + ": is a directory", EISDIR);
                    if (!zt::tools::picture_format(path).empty()) {
                        one(-1, zt::tools::read_gray_picture(path));
                        break;
                    }
                    cv::VideoCapture cap;
                    {
                        zt::tools::StderrSilencer quiet;
                        cap.open(path, cv::CAP_FFMPEG);
                    }
                    if (!cap.isOpened())
                        throw zt::IoError(path + ": not a picture or a video (unknown format)");
                    n = read_capture(cap, name, o, one);
                    if (n == 0)
                        throw zt::IoError(path + ": a video without a frame that can be decoded");
                    break;
                }
            }
        } catch (const zt::tools::UsageError&) {
            throw;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "%s: %s%s\n", kProg,
                         std::string(e.what()).rfind(name, 0) == 0 ? "" : (name + ": ").c_str(),
                         e.what());
            failed++;
        }
    }
    return failed ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
    zt::tools::quiet_opencv();
    Options o;
    auto app = zt::tools::make_app(
        kProg,
        "AprilTag detection on pictures, videos and live input; a listing, or JSON Lines "
        "(--json). INPUT: a picture (PNG, JPEG, PGM...), a video file, /dev/videoN (a V4L2 "
        "camera), a GStreamer pipeline ending in appsink, an image sequence pattern "
        "(img_%04d.png), or - for a stream of PGM frames on stdin.");
    app->add_option("INPUT", o.inputs, "what to detect tags in (see above)")->required();
    app->add_flag("--json", o.json, "one JSON object per picture / frame on stdout (JSON Lines)");
    app->add_option("--family", o.families, "tag family, repeatable (default tag36h11)")
        ->type_name("NAME");
    auto list_families = [] {
        for (const std::string& n : zt::family_names())
            std::printf("%s\n", n.c_str());
    };
    app->add_flag_callback(
        "--list-families",
        [&] {
            list_families();
            throw CLI::Success();
        },
        "print the tag families and exit");
    app->add_option("--backend", o.backend,
                    "where the planes are made: auto, cpu, v4l2 or v4l2=/dev/videoN")
        ->type_name("B");
    app->add_option("--sigma", o.sigma, "blur sigma of the planes in pixels")
        ->type_name("S")
        ->check(zt::tools::range(0, 2));
    app->add_option("--threads", o.threads, "worker threads of the detector")
        ->type_name("N")
        ->check(zt::tools::range(1, 64, true));
    app->add_option("--decimate", o.decimate,
                    "find quads on the frame shrunk D times (apriltag's quad_decimate), refine "
                    "corners and decode at full resolution")
        ->type_name("D")
        ->check(zt::tools::range(1, 4, true));
    app->add_option("--max-hamming", o.max_hamming, "bits the decoder may correct")
        ->type_name("N")
        ->check(zt::tools::range(0, 3, true));
    app->add_option("--frames", o.max_frames,
                    "stop each video or live input after N frames (0: all; live input runs "
                    "until interrupted)")
        ->type_name("N")
        ->check(zt::tools::range(0, 1e9, true));
    app->add_option("--capture-size", o.capture_size, "frame size asked of a /dev/videoN camera")
        ->type_name("WxH")
        ->check(zt::tools::frame_size());
    app->add_option("--draw", o.draw_dir,
                    "write each picture with quads, ids, corner order (0 red, 1 green, 2 blue, "
                    "3 yellow) and, with a pose, axes and distance to DIR/NAME-tags.png")
        ->type_name("DIR");
    app->add_option("--debug", o.debug_dir,
                    "write each stage's picture (edges, clusters in colour, one per cluster, "
                    "segments, quads) to DIR")
        ->type_name("DIR");
    o.pose.add_options(*app);
    // --family list, as before --list-families existed
    for (int i = 1; i + 1 < argc; ++i)
        if (!std::strcmp(argv[i], "--family") && !std::strcmp(argv[i + 1], "list")) {
            list_families();
            return 0;
        }
    app->footer("\nExit status: 0 ok, 1 an input could not be read, 2 usage.\n");
    return zt::tools::run(*app, argc, argv, [&] { return run(o); });
}
