// zynqtag-bench track: zynqtag-track's latency and frame rate on this machine,
// from a video file to MAVLink over UDP and over a serial pseudo-terminal,
// with 1 and 2 detector threads, side by side: each round runs every
// candidate once (zynqtag-track as a child process, in rotating order), so
// machine load hits them alike. Per run: the median of each stage of the
// frames' latency (zynqtag-track's own JSON Lines: capture -> planes -> tags
// -> pose -> send), the median time from capture to the LANDING_TARGET's
// arrival here (its time_usec is the capture time, CLOCK_MONOTONIC, as is
// this side's clock), and the frames per second of its final statistics.
// The rows give min / median / max of those per-run values over the rounds,
// and the worst single frame.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <netinet/in.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <zynqtag/error.hpp>

#include "bench.hpp"
#include "cli.hpp"
#include "render.hpp"

extern char** environ;

namespace {

int g_frames = 120;
double g_video_fps = 30;
std::string g_track;  // zynqtag-track (default: beside zynqtag-bench)
std::string g_keep;   // a folder to keep the video and the runs' records in

void options(CLI::App& app) {
    app.add_option("--frames", g_frames, "frames of the rendered flight video")
        ->capture_default_str()
        ->check(zt::tools::range(10, 10000, true));
    app.add_option("--track", g_track, "the zynqtag-track to run (default: beside zynqtag-bench)")
        ->check(CLI::ExistingFile);
    app.add_option("--keep", g_keep,
                   "write the video, the JSON Lines and the logs into this folder (kept)");
}

constexpr int kW = 640, kH = 480;
constexpr double kTagSize = 0.16;
const char* const kStages[] = {"capture_planes", "planes_tags", "tags_pose", "pose_send",
                               "capture_send"};
constexpr int kNStages = 5;
constexpr uint32_t kLandingTarget = 149;  // MAVLink message id

int64_t now_us() {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

std::string self_dir() {
    char buf[4096];
    const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0)
        throw zt::IoError("/proc/self/exe: " + std::string(std::strerror(errno)), errno);
    std::string s(buf, static_cast<std::size_t>(n));
    return s.substr(0, s.rfind('/'));
}

// A descent over tag36h11 id 3 with clutter and sensor noise, as a camera
// sees it, written as an MJPEG AVI (OpenCV's own writer: no external encoder).
zt::CameraModel write_video(const std::string& path) {
    zt::CameraModel cam = zt::CameraModel::from_vertical_fov(kW, kH, 60);
    cv::VideoWriter w;
    if (!w.open(path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                g_video_fps, cv::Size(kW, kH), true))
        throw zt::IoError(path + ": cannot write an MJPEG AVI");
    w.set(cv::VIDEOWRITER_PROP_QUALITY, 95);
    cv::Mat bgr;
    for (int f = 0; f < g_frames; ++f) {
        const double s = static_cast<double>(f) / (g_frames - 1);
        zt::render::Scene sc;
        sc.camera = cam;
        sc.supersample = 2;
        sc.noise_sigma = 1.5;
        sc.seed = static_cast<uint32_t>(f + 1);
        for (int i = 0; i < 12; ++i) {
            const double cx = std::fmod(97.0 * i + 7.0 * f, kW), cy = std::fmod(53.0 * i, kH);
            const double a = 0.37 * i, r = 10 + (i * 7) % 30;
            zt::render::Polygon p;
            for (int k = 0; k < 4; ++k)
                p.points.push_back(
                    {cx + r * std::cos(a + k * 1.5708), cy + r * std::sin(a + k * 1.5708)});
            p.gray = i % 2 ? 60 : 200;
            sc.clutter.push_back(p);
        }
        zt::render::TagSpec tag;
        tag.id = 3;
        tag.size = kTagSize;
        tag.margin = 1;
        tag.pose.R = zt::render::rotation_from_rvec(0.2 - 0.35 * s, -0.15 + 0.3 * s, 0.5 - s);
        tag.pose.t = {0.12 - 0.2 * s, -0.08 + 0.12 * s, 2.2 - 1.5 * s};
        sc.tags.push_back(tag);
        const zt::Image<uint8_t> img = zt::render::render(sc).image;
        const cv::Mat g(img.height(), img.width(), CV_8UC1, const_cast<uint8_t*>(img.data()),
                        static_cast<std::size_t>(img.stride()));
        cv::cvtColor(g, bgr, cv::COLOR_GRAY2BGR);
        w.write(bgr);
    }
    return cam;
}

struct Candidate {
    bool serial;
    int threads;
    std::string name() const {
        return std::string(serial ? "serial pty" : "udp") + ", " + std::to_string(threads) +
               (threads == 1 ? " thread" : " threads");
    }
};

// One run's figures: per-stage median over its frames, the median capture ->
// arrival, fps; and its worst frames.
struct Run {
    std::array<double, kNStages> median{}, worst{};
    double arrival_median = 0, arrival_worst = 0, fps = 0;
    int frames = 0, landing_targets = 0;
};

double median_of(std::vector<double> v) {
    if (v.empty())
        return NAN;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The LANDING_TARGETs of a MAVLink 2 byte stream: time_usec (the capture
// time) with the arrival time of the chunk that completed the frame.
class Splitter {
  public:
    void feed(const uint8_t* p, std::size_t n, int64_t t_us, std::vector<double>& lat_ms) {
        buf_.insert(buf_.end(), p, p + n);
        std::size_t i = 0;
        for (;;) {
            while (i < buf_.size() && buf_[i] != 0xFD)
                i++;
            if (buf_.size() - i < 10)
                break;
            const std::size_t len = buf_[i + 1];
            const std::size_t total = 12 + len + ((buf_[i + 2] & 1) ? 13 : 0);
            if (buf_.size() - i < total)
                break;
            const uint32_t id = buf_[i + 7] | (buf_[i + 8] << 8) | (buf_[i + 9] << 16);
            if (id == kLandingTarget) {
                uint8_t t[8] = {};  // trailing zeros may be truncated
                std::memcpy(t, &buf_[i + 10], std::min<std::size_t>(8, len));
                uint64_t us = 0;
                for (int k = 7; k >= 0; --k)
                    us = us << 8 | t[k];
                lat_ms.push_back((t_us - static_cast<int64_t>(us)) / 1000.0);
            }
            i += total;
        }
        buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(i));
    }

  private:
    std::vector<uint8_t> buf_;
};

class Bench {
  public:
    Bench(std::string dir, std::string video, zt::CameraModel cam)
        : dir_(std::move(dir)), video_(std::move(video)), cam_(cam) {}

    Run run(const Candidate& c, int round) {
        const std::string tag = std::string(c.serial ? "serial" : "udp") + "-t" +
                                std::to_string(c.threads) + "-r" + std::to_string(round);
        const std::string json = dir_ + "/" + tag + ".jsonl", log = dir_ + "/" + tag + ".log";
        int fd = -1, slave = -1;
        std::string link;
        if (c.serial) {
            char name[256];
            if (::openpty(&fd, &slave, name, nullptr, nullptr) != 0)
                throw zt::IoError(std::string("openpty: ") + std::strerror(errno), errno);
            termios t{};
            tcgetattr(fd, &t);
            cfmakeraw(&t);
            tcsetattr(fd, TCSANOW, &t);
            link = std::string("serial:") + name + ":921600";
        } else {
            fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
            sockaddr_in a{};
            a.sin_family = AF_INET;
            a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
            socklen_t al = sizeof a;
            if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
                ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &al) != 0)
                throw zt::IoError(std::string("udp socket: ") + std::strerror(errno), errno);
            link = "udp:127.0.0.1:" + std::to_string(ntohs(a.sin_port));
        }
        char cam[160];
        std::snprintf(cam, sizeof cam, "%.17g,%.17g,%.17g,%.17g", cam_.fx, cam_.fy, cam_.cx,
                      cam_.cy);
        const std::vector<std::string> argv_s = {g_track,
                                                 "--source",
                                                 video_,
                                                 "--camera",
                                                 cam,
                                                 "--tag-size",
                                                 zt::tools::format_number(kTagSize),
                                                 "--backend",
                                                 "cpu",
                                                 "--threads",
                                                 std::to_string(c.threads),
                                                 "--mavlink",
                                                 link,
                                                 "--json",
                                                 json,
                                                 "--stats",
                                                 "0"};
        std::vector<char*> argv;
        for (const auto& s : argv_s)
            argv.push_back(const_cast<char*>(s.c_str()));
        argv.push_back(nullptr);
        posix_spawn_file_actions_t fa;
        posix_spawn_file_actions_init(&fa);
        posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
        posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        pid_t pid = -1;
        const int se = posix_spawn(&pid, g_track.c_str(), &fa, nullptr, argv.data(), environ);
        posix_spawn_file_actions_destroy(&fa);
        if (se != 0)
            throw zt::IoError(g_track + ": " + std::strerror(se), se);
        // zynqtag-track opens the pty's slave itself; ours is closed so that
        // its last close is the child's
        if (slave >= 0)
            ::close(slave);

        std::vector<double> arrival;
        Splitter split;
        uint8_t buf[4096];
        int status = 0;
        bool done = false;
        const int64_t deadline = now_us() + 600 * 1000000LL;
        int64_t drain_until = 0;
        while (!done || now_us() < drain_until) {
            pollfd p{fd, POLLIN, 0};
            if (::poll(&p, 1, 20) > 0 && (p.revents & POLLIN)) {
                const ssize_t n = ::read(fd, buf, sizeof buf);
                const int64_t t = now_us();
                if (n > 0) {
                    if (c.serial)
                        split.feed(buf, static_cast<std::size_t>(n), t, arrival);
                    else {
                        Splitter one;  // a datagram is one frame
                        one.feed(buf, static_cast<std::size_t>(n), t, arrival);
                    }
                }
            }
            if (!done && ::waitpid(pid, &status, WNOHANG) == pid) {
                done = true;
                drain_until = now_us() + 200000;  // what is still in the socket or the pty
            }
            if (!done && now_us() > deadline) {
                ::kill(pid, SIGKILL);
                ::waitpid(pid, &status, 0);
                ::close(fd);
                throw zt::IoError("zynqtag-track did not finish within 600 s (" + log + ")");
            }
        }
        ::close(fd);
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
            throw zt::IoError("zynqtag-track failed (" + log + ")");
        return read_records(json, arrival);
    }

  private:
    static Run read_records(const std::string& json, const std::vector<double>& arrival) {
        std::ifstream in(json);
        if (!in)
            throw zt::IoError(json + ": not written");
        Run r;
        std::array<std::vector<double>, kNStages> lat;
        std::string line;
        while (std::getline(in, line)) {
            const zt::tools::Json j = zt::tools::Json::parse(line);
            if (j.contains("stats")) {
                r.fps = j.at("stats").at("fps").get<double>();
                continue;
            }
            const auto& l = j.at("latency_ms");
            for (int k = 0; k < kNStages; ++k)
                lat[static_cast<std::size_t>(k)].push_back(l.at(kStages[k]).get<double>());
            r.frames++;
            if (!j.at("mavlink").at("landing_target").is_null())
                r.landing_targets++;
        }
        for (int k = 0; k < kNStages; ++k) {
            const auto& v = lat[static_cast<std::size_t>(k)];
            r.median[static_cast<std::size_t>(k)] = median_of(v);
            r.worst[static_cast<std::size_t>(k)] =
                v.empty() ? NAN : *std::max_element(v.begin(), v.end());
        }
        r.arrival_median = median_of(arrival);
        r.arrival_worst = arrival.empty() ? NAN : *std::max_element(arrival.begin(), arrival.end());
        if (static_cast<int>(arrival.size()) != r.landing_targets)
            throw zt::IoError(json + ": " + std::to_string(r.landing_targets) +
                              " LANDING_TARGET sent, " + std::to_string(arrival.size()) +
                              " arrived");
        return r;
    }

    std::string dir_, video_;
    zt::CameraModel cam_;
};

std::vector<std::pair<std::string, double>> spread(const std::vector<double>& v, double worst) {
    std::vector<double> s = v;
    std::sort(s.begin(), s.end());
    return {
        {"min", s.front()}, {"median", median_of(s)}, {"max", s.back()}, {"worst_frame", worst}};
}

int run(const zt::bench::Args& args) {
    const int rounds = args.rounds > 0 ? args.rounds : 5;
    if (g_track.empty())
        g_track = self_dir() + "/zynqtag-track";
    if (::access(g_track.c_str(), X_OK) != 0)
        throw zt::IoError(g_track + ": not found (build zynqtag-track, or --track PATH)");
    std::string dir = g_keep;
    if (dir.empty()) {
        const char* tmp = std::getenv("TMPDIR");
        std::string templ = std::string(tmp && *tmp ? tmp : "/tmp") + "/zt-bench-track-XXXXXX";
        if (!::mkdtemp(templ.data()))
            throw zt::IoError(templ + ": " + std::strerror(errno), errno);
        dir = templ;
    } else if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
        throw zt::IoError(dir + ": " + std::strerror(errno), errno);
    }
    const std::string video = dir + "/flight.avi";
    const zt::CameraModel cam = write_video(video);

    const std::vector<Candidate> cands = {{false, 1}, {false, 2}, {true, 1}, {true, 2}};
    std::vector<std::vector<Run>> runs(cands.size());
    Bench b(dir, video, cam);
    for (const Candidate& c : cands)
        b.run(c, -1);  // warm-up: page cache, ld.so
    for (int r = 0; r < rounds; ++r)
        for (std::size_t k = 0; k < cands.size(); ++k) {
            const std::size_t i = (k + static_cast<std::size_t>(r)) % cands.size();
            runs[i].push_back(b.run(cands[i], r));
        }

    zt::bench::Report rep("track");
    rep.info("source", std::to_string(g_frames) + " frames, " + std::to_string(kW) + "x" +
                           std::to_string(kH) +
                           " MJPEG AVI (a descent over one tag36h11, clutter, noise), read as "
                           "fast as it decodes");
    rep.info("planes", "cpu backend");
    rep.info("links",
             "udp: 127.0.0.1; serial: a pseudo-terminal pair (openpty), 921600 baud set, "
             "not paced by the pty");
    rep.info("rounds", rounds);
    rep.info("columns",
             "min / median / max over the runs of each run's median frame, ms (fps: "
             "of each run); worst_frame: the slowest frame of all runs");
    if (!g_keep.empty())
        rep.info("records", dir);
    for (std::size_t i = 0; i < cands.size(); ++i) {
        const std::string n = cands[i].name();
        std::vector<double> fps, arr;
        double arr_worst = 0;
        bool all_sent = true;
        for (const Run& r : runs[i]) {
            fps.push_back(r.fps);
            arr.push_back(r.arrival_median);
            arr_worst = std::max(arr_worst, r.arrival_worst);
            all_sent = all_sent && r.frames == g_frames && r.landing_targets == r.frames;
        }
        rep.target(n + ": every frame processed, each with its LANDING_TARGET", all_sent);
        rep.row(n + ": fps", spread(fps, NAN));
        for (int k = 0; k < kNStages; ++k) {
            std::vector<double> v;
            double worst = 0;
            for (const Run& r : runs[i]) {
                v.push_back(r.median[static_cast<std::size_t>(k)]);
                worst = std::max(worst, r.worst[static_cast<std::size_t>(k)]);
            }
            rep.row(n + ": " + kStages[k] + " ms", spread(v, worst));
        }
        rep.row(n + ": capture_arrival ms", spread(arr, arr_worst));
    }
    rep.print(args.json);
    if (g_keep.empty()) {
        for (const Candidate& c : cands)
            for (int r = -1; r < rounds; ++r) {
                const std::string tag = std::string(c.serial ? "serial" : "udp") + "-t" +
                                        std::to_string(c.threads) + "-r" + std::to_string(r);
                std::remove((dir + "/" + tag + ".jsonl").c_str());
                std::remove((dir + "/" + tag + ".log").c_str());
            }
        std::remove(video.c_str());
        ::rmdir(dir.c_str());
    }
    return rep.all_targets_met() ? 0 : 1;
}

}  // namespace

ZT_BENCH_MODE_OPTIONS("track",
                      "zynqtag-track from a video file to MAVLink over UDP and a serial pty, 1 "
                      "and 2 detector threads: per-stage latency and fps",
                      run, options);
