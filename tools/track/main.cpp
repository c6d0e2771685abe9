// zynqtag-track: camera (or video file) in, AprilTag poses out to an autopilot
// as MAVLink 2 (LANDING_TARGET, VISION_POSITION_ESTIMATE, HEARTBEAT), and as
// JSON Lines. docs/board.md is the user's guide; the frames and conventions
// are in flight.hpp.
//
//   zynqtag-track --source /dev/video0 --calib camera.yaml --tag-size 0.16
//                 --mavlink serial:/dev/ttyPS1:921600
//   zynqtag-track --source clip.mp4 --camera 600,600,320,240 --tag-size 0.1
//                 --mavlink udp:127.0.0.1:14550 --json -
//
// The frame path: the source's frame N is queued into the accelerator (FPGA
// through the zynqtag driver, or the CPU on a worker thread); while its planes
// are computed, frame N-1 is detected (on --threads threads), posed and sent.
// A camera frame whose successor is not there yet is finished at once, so the
// pipeline adds no frame of latency.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bundle_arg.hpp"
#include "cli.hpp"
#include "output.hpp"

#include <zynqtag/accel.hpp>
#include <zynqtag/camera.hpp>
#include <zynqtag/detector.hpp>
#include <zynqtag/error.hpp>
#include <zynqtag/pose.hpp>

#include "flight.hpp"
#include "link.hpp"
#include "mavlink.hpp"
#include "source.hpp"

#ifndef ZT_VERSION
#define ZT_VERSION "0"
#endif

namespace {

using namespace zt;
using namespace zt::track;

std::atomic<bool> g_stop{false};
void on_signal(int) {
    g_stop = true;
}

struct Options {
    std::string source;
    std::string size = "640x480";
    std::string pixel_format = "auto";
    int buffers = 4;
    std::string camera, calib, bundle;
    std::vector<std::string> tag_sizes;
    std::vector<std::string> families;
    std::string backend = "auto";
    double sigma = 0.8;
    int threads = 2;
    int max_hamming = 2;
    int landing_id = -1;
    bool landing_position = true;  // LANDING_TARGET position_valid (PX4: false)
    std::string extrinsics = "down";
    std::vector<std::string> mavlink;
    int sysid = 1, compid = 191;  // MAV_COMP_ID_ONBOARD_COMPUTER
    double heartbeat_hz = 1.0;
    std::string messages = "landing_target,vision_position_estimate";
    std::string json;
    double stats_s = 10;
    long max_frames = 0;
    double duration_s = 0;
    int timeout_ms = 2000;
    bool quiet = false;
};

// ---- sizes ------------------------------------------------------------------

// (family, id) keys looked up by a detection's const char* family without
// making a std::string (no allocation per frame for a long family name).
struct FamilyIdLess {
    using is_transparent = void;
    static const char* name(const std::pair<std::string, int>& k) { return k.first.c_str(); }
    static const char* name(const std::pair<const char*, int>& k) { return k.first; }
    template <class A, class B>
    bool operator()(const A& a, const B& b) const {
        const int c = std::strcmp(name(a), name(b));
        return c < 0 || (c == 0 && a.second < b.second);
    }
};

struct Sizes {
    double fallback = 0;
    std::map<int, double> by_id;
    std::map<std::pair<std::string, int>, double, FamilyIdLess> by_family_id;
};

void parse_size(const std::string& v, Sizes& s) {
    auto number = [&](const std::string& t) {
        char* end = nullptr;
        const double d = std::strtod(t.c_str(), &end);
        if (t.empty() || *end || !(d > 0) || !std::isfinite(d))
            throw InvalidArgument("'" + v + "': '" + t + "' is not a positive size in metres");
        return d;
    };
    const std::size_t eq = v.find('=');
    if (eq == std::string::npos) {
        s.fallback = number(v);
        return;
    }
    const std::string key = v.substr(0, eq);
    const double m = number(v.substr(eq + 1));
    const std::size_t colon = key.find(':');
    const std::string id_s = colon == std::string::npos ? key : key.substr(colon + 1);
    char* end = nullptr;
    const long id = std::strtol(id_s.c_str(), &end, 10);
    if (id_s.empty() || *end || id < 0)
        throw InvalidArgument("'" + v + "': expected M, ID=M or FAMILY:ID=M");
    if (colon == std::string::npos)
        s.by_id[static_cast<int>(id)] = m;
    else
        s.by_family_id[{key.substr(0, colon), static_cast<int>(id)}] = m;
}

// ---- statistics ---------------------------------------------------------------

struct Stage {
    double min = 0, max = 0, sum = 0;
    uint64_t n = 0;
    void add(double ms) {
        if (!n || ms < min)
            min = ms;
        if (!n || ms > max)
            max = ms;
        sum += ms;
        n++;
    }
};

constexpr int kStages = 5;
const char* const kStageNames[kStages] = {"capture_planes", "planes_tags", "tags_pose", "pose_send",
                                          "capture_send"};

struct Window {
    int64_t start_us = 0;
    uint64_t frames_in0 = 0, processed = 0, dropped0 = 0, lost = 0, with_target = 0;
    Stage stage[kStages];
};

// ---- JSON, straight to the stream (no allocation) ------------------------------

void jnum(FILE* f, double v) {
    if (std::isfinite(v))
        std::fprintf(f, "%.10g", v);
    else
        std::fputs("null", f);
}
void jarr(FILE* f, const double* v, int n) {
    std::fputc('[', f);
    for (int i = 0; i < n; ++i) {
        if (i)
            std::fputs(", ", f);
        jnum(f, v[i]);
    }
    std::fputc(']', f);
}
void jstr(FILE* f, const char* s) {
    std::fputc('"', f);
    for (; *s; ++s) {
        const unsigned char c = static_cast<unsigned char>(*s);
        if (c == '"' || c == '\\')
            std::fprintf(f, "\\%c", c);
        else if (c < 0x20)
            std::fprintf(f, "\\u%04x", c);
        else
            std::fputc(c, f);
    }
    std::fputc('"', f);
}

void json_pose(FILE* f, const PoseResult& p) {
    std::fputs("{\"R\": ", f);
    jarr(f, p.best.pose.R.data(), 9);
    std::fputs(", \"t\": ", f);
    jarr(f, p.best.pose.t.data(), 3);
    std::fputs(", \"error\": ", f);
    jnum(f, p.best.error);
    std::fputs(", \"alt\": ", f);
    if (p.alt.valid) {
        std::fputs("{\"R\": ", f);
        jarr(f, p.alt.pose.R.data(), 9);
        std::fputs(", \"t\": ", f);
        jarr(f, p.alt.pose.t.data(), 3);
        std::fputs(", \"error\": ", f);
        jnum(f, p.alt.error);
        std::fputc('}', f);
    } else {
        std::fputs("null", f);
    }
    double sd[6];
    for (int k = 0; k < 6; ++k)
        sd[k] = std::sqrt(std::max(0.0, p.covariance[static_cast<std::size_t>(7 * k)]));
    const CameraInTag c = camera_in_tag(p.best.pose);
    std::fputs(", \"std\": ", f);
    jarr(f, sd, 6);
    std::fputs(", \"camera\": {\"R\": ", f);
    jarr(f, c.pose.R.data(), 9);
    std::fputs(", \"t\": ", f);
    jarr(f, c.pose.t.data(), 3);
    std::fprintf(f, ", \"pitch\": ");
    jnum(f, c.pitch_deg);
    std::fprintf(f, ", \"roll\": ");
    jnum(f, c.roll_deg);
    std::fprintf(f, ", \"yaw\": ");
    jnum(f, c.yaw_deg);
    std::fputs("}}", f);
}

// ---- the tracker --------------------------------------------------------------

constexpr int kMaxDetections = 64;

class Tracker {
  public:
    explicit Tracker(const Options& o) : o_(o) {}
    int run();

  private:
    struct Pending {
        bool valid = false;
        Frame f;
        uint64_t cookie = 0;
        Output out;
        int64_t t_planes = 0;
    };

    void setup();
    void open_accel();
    void fallback_to_cpu(const char* why);
    bool queue(const Frame& f, uint64_t cookie);
    bool reap_late();
    void timed_out();
    bool dequeue(Pending& p);
    void drain();
    void finish(Pending& p);
    void heartbeat_if_due(int64_t now);
    void report(bool final_report);
    double size_for(const Detection& d) const;
    void info(const char* fmt, const std::string& s) const {
        if (!o_.quiet)
            std::fprintf(stderr, fmt, s.c_str());
    }

    const Options& o_;
    SourceConfig scfg_;
    std::unique_ptr<Source> src_;
    std::unique_ptr<Accelerator> acc_;
    bool cpu_forced_ = false;
    int timeouts_ = 0;  // consecutive
    std::unique_ptr<Detector> det_;
    CameraModel cam_;
    Sizes sizes_;
    Bundle bundle_;
    bool have_bundle_ = false;
    double bundle_extent_ = 0;
    Extrinsics ext_;
    bool send_lt_ = false, send_vpe_ = false;
    std::vector<std::unique_ptr<Link>> links_;
    std::vector<mavlink::Encoder> enc_;
    FILE* json_ = nullptr;
    bool json_close_ = false;
    std::string backend_desc_;
    std::string backend_json_;  // {"kind": ..., "device": ..., "reason": ...}, made per open

    // per frame, reused: kMaxDetections observations kept in place (their
    // family strings assigned, never re-made), the first nd of a frame used
    std::vector<BundleObservation> seen_;
    PoseResult poses_[kMaxDetections];
    bool posed_[kMaxDetections] = {};

    // tracking state
    bool tracking_ = false;
    int last_target_ = -2;  // -1 bundle, >= 0 tag index key (id)
    uint8_t reset_counter_ = 0;
    int64_t next_heartbeat_us_ = 0;

    // statistics
    uint64_t processed_ = 0, lost_ = 0, with_target_ = 0, accel_faults_ = 0;
    int64_t start_us_ = 0, next_report_us_ = 0;
    Window win_, total_;
};

double Tracker::size_for(const Detection& d) const {
    const auto fi = sizes_.by_family_id.find(std::pair<const char*, int>(d.family, d.id));
    if (fi != sizes_.by_family_id.end())
        return fi->second;
    const auto ii = sizes_.by_id.find(d.id);
    if (ii != sizes_.by_id.end())
        return ii->second;
    if (have_bundle_)
        if (const BundleTag* t = bundle_.find(d.family, d.id))
            return t->size;
    return sizes_.fallback;
}

void Tracker::setup() {
    for (const std::string& s : o_.tag_sizes)
        parse_size(s, sizes_);
    if (!o_.camera.empty())
        cam_ = CameraModel::parse(o_.camera);
    else
        cam_ = read_opencv_calibration(o_.calib);
    if (!o_.bundle.empty()) {
        // an apriltag_ros tags.yaml names no family: its tags are of the first --family
        zt::tools::BundleArg b = zt::tools::read_bundle_arg(
            o_.bundle, o_.families.empty() ? "tag36h11" : o_.families[0]);
        bundle_ = std::move(b.bundle);
        have_bundle_ = true;
        for (const auto& [id, size] : b.standalone)  // its standalone sizes, unless given
            sizes_.by_id.emplace(id, size);
        for (const BundleTag& t : bundle_.tags) {
            const double r = std::sqrt(t.pose.t[0] * t.pose.t[0] + t.pose.t[1] * t.pose.t[1] +
                                       t.pose.t[2] * t.pose.t[2]);
            bundle_extent_ = std::max(bundle_extent_, 2 * r + t.size * std::sqrt(2.0));
        }
    }
    ext_ = parse_extrinsics(o_.extrinsics);
    send_lt_ = o_.messages.find("landing_target") != std::string::npos;
    send_vpe_ = o_.messages.find("vision_position_estimate") != std::string::npos;

    DetectorParams p;
    p.sigma = o_.sigma;
    p.threads = o_.threads;
    p.max_hamming = o_.max_hamming;
    std::vector<std::string> fam = o_.families;
    if (fam.empty())
        fam.push_back("tag36h11");
    det_ = std::make_unique<Detector>(fam, p);
    seen_.resize(kMaxDetections);

    for (const std::string& m : o_.mavlink) {
        links_.push_back(std::make_unique<Link>(m));
        enc_.emplace_back(static_cast<uint8_t>(o_.sysid), static_cast<uint8_t>(o_.compid));
    }
    if (o_.json == "-") {
        json_ = stdout;
    } else if (!o_.json.empty()) {
        json_ = std::fopen(o_.json.c_str(), "w");
        if (!json_)
            throw IoError(o_.json + ": " + std::strerror(errno), errno);
        json_close_ = true;
    }

    scfg_.source = o_.source;
    const std::size_t x = o_.size.find('x');
    scfg_.width = std::atoi(o_.size.c_str());
    scfg_.height = x == std::string::npos ? 0 : std::atoi(o_.size.c_str() + x + 1);
    scfg_.fourcc = fourcc_from_string(o_.pixel_format);
    scfg_.buffers = o_.buffers;
    scfg_.timeout_ms = o_.timeout_ms;
    src_ = open_source(scfg_);
    info("zynqtag-track: source %s\n", src_->description());
    zt::tools::check_calibration_size(cam_, o_.calib.empty() ? "--camera" : o_.calib, src_->width(),
                                      src_->height());
}

void Tracker::open_accel() {
    acc_.reset();
    AccelConfig c;
    const std::string& b = o_.backend;
    if (cpu_forced_ || b == "cpu")
        c.backend = BackendKind::Cpu;
    else if (b == "auto")
        c.backend = BackendKind::Auto;
    else {
        c.backend = BackendKind::V4l2;
        if (b.size() > 5)
            c.device = b.substr(5);
    }
    c.width = src_->width();
    c.height = src_->height();
    c.in_stride = src_->accel_stride();
    c.sigma_centi = static_cast<int>(o_.sigma * 100 + 0.5);
    c.planes = kPlanesGradient;
    c.in_flight = 2;
    c.timeout_ms = o_.timeout_ms;
    acc_ = Accelerator::open(c);
    backend_desc_ = acc_->description();
    const zt::tools::Json bj = zt::tools::backend_json(
        acc_->kind() == BackendKind::V4l2 ? "v4l2" : "cpu", acc_->device(), acc_->reason());
    backend_json_ = "{\"kind\": " + bj["kind"].dump() + ", \"device\": " + bj["device"].dump() +
                    ", \"reason\": " + bj["reason"].dump() + "}";
    info("zynqtag-track: planes on %s\n", backend_desc_);
}

void Tracker::fallback_to_cpu(const char* why) {
    accel_faults_++;
    std::fprintf(stderr, "zynqtag-track: accelerator failed: %s\n", why);
    if (acc_ && acc_->kind() == BackendKind::V4l2) {
        std::fprintf(stderr, "zynqtag-track: the FPGA device is gone: falling back to the CPU\n");
        cpu_forced_ = true;
    }
    open_accel();
}

// A late frame (the device answered after the timeout) holds a slot: its
// planes are dropped (counted) when they come.
bool Tracker::reap_late() {
    while (acc_->free_slots() == 0 && acc_->queued() > 0) {
        auto late = acc_->dequeue(o_.timeout_ms);
        if (!late)
            return false;
        late->release();  // its frame was counted when it timed out
    }
    return acc_->free_slots() > 0;
}

// The device did not answer in time: the frame is dropped; three times in a
// row and the device is taken for gone.
void Tracker::timed_out() {
    if (++timeouts_ >= 3) {
        timeouts_ = 0;
        fallback_to_cpu("no planes within the timeout, three frames in a row");
    } else {
        std::fprintf(stderr, "zynqtag-track: no planes within %d ms: frame dropped\n",
                     o_.timeout_ms);
    }
}

bool Tracker::queue(const Frame& f, uint64_t cookie) {
    try {
        if (!reap_late()) {
            timed_out();
            return false;
        }
        src_->queue_into(*acc_, f, cookie);
        return true;
    } catch (const Error& e) {
        fallback_to_cpu(e.what());
    }
    try {
        src_->queue_into(*acc_, f, cookie);
        return true;
    } catch (const Error& e) {
        std::fprintf(stderr, "zynqtag-track: frame dropped: %s\n", e.what());
        return false;
    }
}

bool Tracker::dequeue(Pending& p) {
    try {
        for (;;) {
            auto out = acc_->dequeue(o_.timeout_ms);
            if (!out) {
                timed_out();
                return false;
            }
            if (out->cookie() != p.cookie) {  // a late frame's planes (counted already)
                out->release();
                continue;
            }
            timeouts_ = 0;
            p.out = std::move(*out);
            p.t_planes = monotonic_us();
            return true;
        }
    } catch (const Error& e) {
        fallback_to_cpu(e.what());
    }
    return false;
}

void Tracker::drain() {
    while (acc_ && acc_->queued() > 0) {
        try {
            if (!acc_->dequeue(o_.timeout_ms))
                break;
        } catch (const Error&) {
        }
        lost_++;
    }
}

void Tracker::heartbeat_if_due(int64_t now) {
    if (links_.empty() || o_.heartbeat_hz <= 0 || now < next_heartbeat_us_)
        return;
    next_heartbeat_us_ = now + static_cast<int64_t>(1e6 / o_.heartbeat_hz);
    mavlink::Heartbeat hb;
    uint8_t buf[mavlink::kMaxFrame];
    for (std::size_t i = 0; i < links_.size(); ++i)
        links_[i]->send(buf, enc_[i].encode(hb, buf));
}

void Tracker::finish(Pending& p) {
    const Frame& f = p.f;
    const std::vector<Detection>& dets = det_->detect(f.gray, p.out.planes());
    const int64_t t_tags = monotonic_us();
    p.out.release();

    // poses
    const int nd = std::min<int>(static_cast<int>(dets.size()), kMaxDetections);
    cam_.width = f.gray.width;
    cam_.height = f.gray.height;
    int best = -1;
    double best_area = 0;
    for (int i = 0; i < nd; ++i) {
        const Detection& d = dets[static_cast<std::size_t>(i)];
        posed_[i] = false;
        const double s = size_for(d);
        if (!(s > 0))
            continue;
        std::array<Vec2, 4> c;
        for (int k = 0; k < 4; ++k)
            c[static_cast<std::size_t>(k)] = {d.corners[k][0], d.corners[k][1]};
        if (!try_estimate_tag_pose(c, s, cam_, {}, poses_[i]))
            continue;
        posed_[i] = true;
        double area = 0;
        for (int k = 0; k < 4; ++k)
            area += d.corners[k][0] * d.corners[(k + 1) & 3][1] -
                    d.corners[(k + 1) & 3][0] * d.corners[k][1];
        area = std::abs(area) / 2;
        if (o_.landing_id >= 0 ? d.id == o_.landing_id && best < 0 : area > best_area) {
            best = i;
            best_area = area;
        }
    }
    bool bundle_ok = false;
    int bundle_used = 0;
    PoseResult bundle_pose;
    const char* bundle_failure = nullptr;
    if (have_bundle_) {
        for (int i = 0; i < nd; ++i) {
            const Detection& d = dets[static_cast<std::size_t>(i)];
            BundleObservation& ob = seen_[static_cast<std::size_t>(i)];
            ob.family.assign(d.family);
            ob.id = d.id;
            for (int k = 0; k < 4; ++k)
                ob.corners[static_cast<std::size_t>(k)] = {d.corners[k][0], d.corners[k][1]};
        }
        bundle_ok = try_estimate_bundle_pose(bundle_, seen_.data(), static_cast<std::size_t>(nd),
                                             cam_, {}, bundle_pose, &bundle_used);
        if (!bundle_ok)
            bundle_failure = "no tag of the bundle seen";
    }
    const int64_t t_pose = monotonic_us();

    // the target: the bundle when seen, else the chosen tag
    const PoseResult* target = nullptr;
    double target_size = 0;
    int target_key = -2;
    uint8_t target_num = 0;
    if (bundle_ok) {
        target = &bundle_pose;
        target_size = bundle_extent_;
        target_key = -1;
    } else if (best >= 0) {
        target = &poses_[best];
        const Detection& d = dets[static_cast<std::size_t>(best)];
        target_size = size_for(d);
        target_key = d.id;
        target_num = static_cast<uint8_t>(d.id & 0xFF);
    }
    mavlink::LandingTarget lt;
    mavlink::VisionPositionEstimate vpe;
    if (target) {
        if (!tracking_ || target_key != last_target_)
            if (processed_ > 0 && (tracking_ || last_target_ != -2))
                reset_counter_++;
        tracking_ = true;
        last_target_ = target_key;
        lt = landing_target(target->best.pose, target_size, ext_, f.capture_us, target_num);
        if (!o_.landing_position) {  // angles only (PX4 takes no body-frame position)
            lt.position_valid = 0;
            lt.x = lt.y = lt.z = 0;
            lt.q[0] = 1;
            lt.q[1] = lt.q[2] = lt.q[3] = 0;
        }
        vpe = vision_position(*target, ext_, f.capture_us, reset_counter_);
        uint8_t buf[mavlink::kMaxFrame];
        for (std::size_t i = 0; i < links_.size(); ++i) {
            if (send_lt_)
                links_[i]->send(buf, enc_[i].encode(lt, buf));
            if (send_vpe_)
                links_[i]->send(buf, enc_[i].encode(vpe, buf));
        }
        with_target_++;
    } else {
        tracking_ = false;
    }
    const int64_t t_send = monotonic_us();

    // statistics
    processed_++;
    const double lat[kStages] = {(p.t_planes - static_cast<int64_t>(f.capture_us)) / 1000.0,
                                 (t_tags - p.t_planes) / 1000.0, (t_pose - t_tags) / 1000.0,
                                 (t_send - t_pose) / 1000.0,
                                 (t_send - static_cast<int64_t>(f.capture_us)) / 1000.0};
    for (int k = 0; k < kStages; ++k) {
        win_.stage[k].add(lat[k]);
        total_.stage[k].add(lat[k]);
    }

    if (json_) {
        FILE* j = json_;
        const DetectorStats& s = det_->stats();
        std::fprintf(j, "{\"schema\": %d, \"image\": ", zt::tools::kJsonSchema);
        jstr(j, o_.source.c_str());
        std::fprintf(j, ", \"frame\": %lld, \"width\": %d, \"height\": %d, \"backend\": ",
                     static_cast<long long>(f.index), f.gray.width, f.gray.height);
        std::fputs(backend_json_.c_str(), j);
        std::fputs(", \"timing_ms\": {", j);
        for (int k = 0; k < DetectorStats::kStages; k++)
            std::fprintf(j, "\"%s\": %.3f, ", DetectorStats::kStageNames[k], s.stage_ms[k]);
        std::fprintf(j, "\"total\": %.3f}, \"capture_us\": %llu, \"latency_ms\": {", s.total_ms,
                     static_cast<unsigned long long>(f.capture_us));
        for (int k = 0; k < kStages; ++k)
            std::fprintf(j, "%s\"%s\": %.3f", k ? ", " : "", kStageNames[k], lat[k]);
        std::fputs("}, \"detections\": [", j);
        for (int i = 0; i < nd; ++i) {
            const Detection& d = dets[static_cast<std::size_t>(i)];
            std::fprintf(j,
                         "%s{\"family\": \"%s\", \"id\": %d, \"hamming\": %d, \"margin\": %.3f, "
                         "\"center\": [%.4f, %.4f], \"corners\": [",
                         i ? ", " : "", d.family, d.id, d.hamming, d.margin, d.center[0],
                         d.center[1]);
            for (int k = 0; k < 4; k++)
                std::fprintf(j, "%s[%.4f, %.4f]", k ? ", " : "", d.corners[k][0], d.corners[k][1]);
            std::fputs("], \"pose\": ", j);
            if (posed_[i])
                json_pose(j, poses_[i]);
            else
                std::fputs(size_for(d) > 0 ? "null, \"pose_failure\": \"degenerate corners\""
                                           : "null, \"pose_failure\": \"no size for this id "
                                             "(--tag-size)\"",
                           j);
            std::fputc('}', j);
        }
        std::fputc(']', j);
        if (have_bundle_) {
            std::fprintf(j, ", \"bundle\": {\"tags_used\": %d, \"pose\": ", bundle_used);
            if (bundle_ok)
                json_pose(j, bundle_pose);
            else {
                std::fputs("null, \"pose_failure\": ", j);
                jstr(j, bundle_failure ? bundle_failure : "");
            }
            std::fputc('}', j);
        }
        std::fputs(", \"mavlink\": {\"landing_target\": ", j);
        if (target && send_lt_) {
            std::fprintf(j,
                         "{\"time_usec\": %llu, \"target_num\": %u, \"frame\": %u, \"angle_x\": ",
                         static_cast<unsigned long long>(lt.time_usec), lt.target_num, lt.frame);
            jnum(j, lt.angle_x);
            std::fputs(", \"angle_y\": ", j);
            jnum(j, lt.angle_y);
            std::fputs(", \"distance\": ", j);
            jnum(j, lt.distance);
            std::fputs(", \"size_x\": ", j);
            jnum(j, lt.size_x);
            std::fputs(", \"size_y\": ", j);
            jnum(j, lt.size_y);
            const double xyz[3] = {lt.x, lt.y, lt.z}, q[4] = {lt.q[0], lt.q[1], lt.q[2], lt.q[3]};
            std::fputs(", \"x\": ", j);
            jnum(j, xyz[0]);
            std::fputs(", \"y\": ", j);
            jnum(j, xyz[1]);
            std::fputs(", \"z\": ", j);
            jnum(j, xyz[2]);
            std::fputs(", \"q\": ", j);
            jarr(j, q, 4);
            std::fprintf(j, ", \"type\": %u, \"position_valid\": %u}", lt.type, lt.position_valid);
        } else {
            std::fputs("null", j);
        }
        std::fputs(", \"vision_position_estimate\": ", j);
        if (target && send_vpe_) {
            std::fprintf(j, "{\"usec\": %llu, \"x\": ", static_cast<unsigned long long>(vpe.usec));
            jnum(j, vpe.x);
            std::fputs(", \"y\": ", j);
            jnum(j, vpe.y);
            std::fputs(", \"z\": ", j);
            jnum(j, vpe.z);
            std::fputs(", \"roll\": ", j);
            jnum(j, vpe.roll);
            std::fputs(", \"pitch\": ", j);
            jnum(j, vpe.pitch);
            std::fputs(", \"yaw\": ", j);
            jnum(j, vpe.yaw);
            double cov[21];
            for (int k = 0; k < 21; ++k)
                cov[k] = vpe.covariance[k];
            std::fputs(", \"covariance\": ", j);
            jarr(j, cov, 21);
            std::fprintf(j, ", \"reset_counter\": %u}", vpe.reset_counter);
        } else {
            std::fputs("null", j);
        }
        std::fputs("}}\n", j);
        std::fflush(j);
    }
    src_->release(f);
    p.valid = false;
}

void Tracker::report(bool final_report) {
    const int64_t now = monotonic_us();
    Window& w = final_report ? total_ : win_;
    const double secs = (now - w.start_us) / 1e6;
    const uint64_t in = src_->frames_in - w.frames_in0;
    const uint64_t proc = processed_ - w.processed;
    const uint64_t drop = src_->dropped - w.dropped0 + (lost_ - w.lost);
    const uint64_t tgt = with_target_ - w.with_target;
    uint64_t sent = 0, errs = 0;
    for (const auto& l : links_) {
        sent += l->stats().frames;
        errs += l->stats().errors;
    }
    if (!o_.quiet || final_report) {
        std::fprintf(stderr,
                     "zynqtag-track: %s %.1f s: frames in %llu, processed %llu, dropped %llu, with "
                     "target %llu; %.1f fps",
                     final_report ? "total" : "stats", secs, static_cast<unsigned long long>(in),
                     static_cast<unsigned long long>(proc), static_cast<unsigned long long>(drop),
                     static_cast<unsigned long long>(tgt), secs > 0 ? proc / secs : 0.0);
        std::fprintf(stderr, "; latency ms min/mean/max:");
        for (int k = 0; k < kStages; ++k) {
            const Stage& s = w.stage[k];
            std::fprintf(stderr, " %s %.2f/%.2f/%.2f", kStageNames[k], s.min,
                         s.n ? s.sum / static_cast<double>(s.n) : 0.0, s.max);
        }
        std::fprintf(stderr, "; mavlink frames sent %llu, lost %llu\n",
                     static_cast<unsigned long long>(sent), static_cast<unsigned long long>(errs));
    }
    if (json_) {
        std::fprintf(
            json_,
            "{\"schema\": %d, \"stats\": {\"final\": %s, \"seconds\": %.3f, \"frames_in\": %llu, "
            "\"processed\": %llu, \"dropped\": %llu, \"with_target\": %llu, \"fps\": %.3f, "
            "\"backend\": ",
            zt::tools::kJsonSchema, final_report ? "true" : "false", secs,
            static_cast<unsigned long long>(in), static_cast<unsigned long long>(proc),
            static_cast<unsigned long long>(drop), static_cast<unsigned long long>(tgt),
            secs > 0 ? proc / secs : 0.0);
        std::fputs(backend_json_.c_str(), json_);
        std::fputs(", \"latency_ms\": {", json_);
        for (int k = 0; k < kStages; ++k) {
            const Stage& s = w.stage[k];
            std::fprintf(json_, "%s\"%s\": {\"min\": %.3f, \"mean\": %.3f, \"max\": %.3f}",
                         k ? ", " : "", kStageNames[k], s.min,
                         s.n ? s.sum / static_cast<double>(s.n) : 0.0, s.max);
        }
        std::fprintf(json_,
                     "}, \"mavlink_sent\": %llu, \"mavlink_lost\": %llu, \"source_errors\": %llu, "
                     "\"source_corrupt\": %llu, \"accel_faults\": %llu}}\n",
                     static_cast<unsigned long long>(sent), static_cast<unsigned long long>(errs),
                     static_cast<unsigned long long>(src_->errors),
                     static_cast<unsigned long long>(src_->corrupt),
                     static_cast<unsigned long long>(accel_faults_));
        std::fflush(json_);
    }
    if (!final_report) {
        win_ = Window{};
        win_.start_us = now;
        win_.frames_in0 = src_->frames_in;
        win_.processed = processed_;
        win_.dropped0 = src_->dropped;
        win_.lost = lost_;
        win_.with_target = with_target_;
    }
}

int Tracker::run() {
    setup();
    open_accel();
    start_us_ = monotonic_us();
    win_.start_us = total_.start_us = start_us_;
    next_report_us_ = start_us_ + static_cast<int64_t>(o_.stats_s * 1e6);
    const int64_t end_us =
        o_.duration_s > 0 ? start_us_ + static_cast<int64_t>(o_.duration_s * 1e6) : INT64_MAX;
    Pending pending;
    uint64_t cookie = 0;
    int rc = 0;
    while (!g_stop) {
        int64_t now = monotonic_us();
        heartbeat_if_due(now);
        if (o_.stats_s > 0 && now >= next_report_us_) {
            report(false);
            next_report_us_ = now + static_cast<int64_t>(o_.stats_s * 1e6);
        }
        if (now >= end_us || (o_.max_frames > 0 && static_cast<long>(processed_) >= o_.max_frames))
            break;
        // wait at most until the next heartbeat
        int wait = o_.timeout_ms;
        if (!links_.empty())
            wait = static_cast<int>(
                std::max<int64_t>(1, std::min<int64_t>(wait, (next_heartbeat_us_ - now) / 1000)));
        Pending cur;
        const Next r = src_->next(cur.f, wait);
        if (r == Next::End)
            break;
        if (r == Next::Lost) {
            // the camera's buffers are gone: drop what is in flight
            if (pending.valid) {
                pending.out.release();
                pending.valid = false;
                lost_++;
            }
            drain();
            continue;
        }
        if (r == Next::Timeout)
            continue;
        if (cur.f.gray.width != acc_->config().width ||
            cur.f.gray.height != acc_->config().height ||
            src_->accel_stride() != acc_->config().in_stride) {
            if (pending.valid)
                finish(pending);
            drain();
            open_accel();  // the camera came back with another format
        }
        cur.cookie = cookie;
        if (!queue(cur.f, cookie++)) {
            src_->release(cur.f);
            lost_++;
            continue;
        }
        if (pending.valid)
            finish(pending);
        if (!dequeue(cur)) {
            src_->release(cur.f);
            lost_++;
            continue;
        }
        cur.valid = true;
        pending = std::move(cur);
        // nothing to overlap with: finish now rather than a frame later
        if (src_->live() && !src_->ready())
            finish(pending);
    }
    if (pending.valid)
        finish(pending);
    drain();
    report(true);
    if (src_->errors && !src_->live())
        rc = 1;
    if (json_close_ && std::fclose(json_) != 0) {
        std::fprintf(stderr, "zynqtag-track: %s: %s\n", o_.json.c_str(), std::strerror(errno));
        rc = 1;
    }
    return rc;
}

// ---- command line and configuration --------------------------------------------

template <class F>
CLI::Validator check(const char* what, F f) {
    return CLI::Validator(
        [f](std::string& v) -> std::string {
            try {
                f(v);
            } catch (const std::exception& e) {
                return e.what();
            }
            return {};
        },
        what);
}

// Every option; config files take the same names (without the dashes).
void define(CLI::App& app, Options& o) {
    app.set_config("--config", "", "configuration file (TOML: key = value, the long option names)");
    app.allow_config_extras(CLI::config_extras_mode::error);

    app.add_option("--source", o.source,
                   "camera (/dev/videoN), video file, image, or image sequence (frames/%04d.pgm)");
    app.add_option("--size", o.size, "camera frame size WxH")
        ->capture_default_str()
        ->type_name("WxH")
        ->check(zt::tools::frame_size());
    app.add_option("--pixel-format", o.pixel_format,
                   "camera format: auto, GREY, YUYV, NV12, NV12M, MJPEG, JPEG")
        ->capture_default_str()
        ->check(check("FORMAT", [](const std::string& v) { fourcc_from_string(v); }));
    app.add_option("--buffers", o.buffers, "camera buffers")
        ->capture_default_str()
        ->check(zt::tools::range(2, 32, true));
    app.add_option("--camera", o.camera, "intrinsics fx,fy,cx,cy[,k1,k2,p1,p2[,k3]] (OpenCV's)")
        ->check(check("INTRINSICS", [](const std::string& v) { CameraModel::parse(v); }));
    app.add_option("--calib", o.calib,
                   "calibration: OpenCV YAML/XML or ROS camera_info YAML (plumb_bob or "
                   "equidistant), for the frame size of --source")
        ->check(CLI::ExistingFile)
        ->excludes("--camera");
    app.add_option("--tag-size", o.tag_sizes, "tag size in metres; ID=M or FAMILY:ID=M for one id")
        ->check(check("SIZE", [](const std::string& v) {
            Sizes s;
            parse_size(v, s);
        }));
    app.add_option("--bundle", o.bundle,
                   "tag bundle layout (FAMILY ID SIZE X Y Z [RX RY RZ]), or an apriltag_ros "
                   "tags.yaml (FILE:NAME picks one of its bundles; its tags are of the first "
                   "--family, its standalone tags' sizes apply unless --tag-size gives them)")
        ->check(zt::tools::bundle_file());
    app.add_option("--family", o.families, "tag family, repeatable (default tag36h11)")
        ->check(check("FAMILY", [](const std::string& v) {
            const auto n = family_names();
            if (std::find(n.begin(), n.end(), v) == n.end())
                throw InvalidArgument("unknown family '" + v + "'");
        }));
    app.add_option("--backend", o.backend, "planes on: auto, cpu, v4l2 or v4l2=/dev/videoN")
        ->capture_default_str()
        ->check(check("BACKEND", [](const std::string& v) {
            if (v != "auto" && v != "cpu" && v != "v4l2" && v.rfind("v4l2=", 0) != 0)
                throw InvalidArgument("expected auto, cpu, v4l2 or v4l2=/dev/videoN, got '" + v +
                                      "'");
        }));
    app.add_option("--sigma", o.sigma, "blur sigma of the planes, pixels")
        ->capture_default_str()
        ->check(zt::tools::range(0.0, 2.0));
    app.add_option("--threads", o.threads, "detector threads")
        ->capture_default_str()
        ->check(zt::tools::range(1, 64, true));
    app.add_option("--max-hamming", o.max_hamming, "bits the decoder may correct")
        ->capture_default_str()
        ->check(zt::tools::range(0, 3, true));
    app.add_option("--landing-position", o.landing_position,
                   "LANDING_TARGET with the body-frame position (true, ArduPilot) or angles only "
                   "(false, PX4)")
        ->capture_default_str();
    app.add_option("--landing-id", o.landing_id,
                   "the tag to land on (default: the bundle, else the largest tag seen)")
        ->check(zt::tools::range(0, 65535, true));
    app.add_option("--extrinsics", o.extrinsics,
                   "camera in the body frame: down, forward, or R (9, row-major) and x,y,z")
        ->capture_default_str()
        ->check(check("EXTRINSICS", [](const std::string& v) { parse_extrinsics(v); }));
    app.add_option("--mavlink", o.mavlink, "udp:HOST:PORT or serial:DEVICE:BAUD, repeatable")
        ->check(check("LINK", [](const std::string& v) { check_link_spec(v); }));
    app.add_option("--sysid", o.sysid, "MAVLink system id")
        ->capture_default_str()
        ->check(zt::tools::range(1, 255, true));
    app.add_option("--compid", o.compid, "MAVLink component id")
        ->capture_default_str()
        ->check(zt::tools::range(1, 255, true));
    app.add_option("--heartbeat-rate", o.heartbeat_hz, "HEARTBEAT rate, Hz (0: none)")
        ->capture_default_str()
        ->check(zt::tools::range(0.0, 50.0));
    app.add_option("--messages", o.messages,
                   "messages per frame: landing_target, vision_position_estimate (comma list)")
        ->capture_default_str()
        ->check(check("LIST", [](const std::string& v) {
            std::size_t p = 0;
            while (p <= v.size()) {
                const std::size_t c = std::min(v.find(',', p), v.size());
                const std::string m = v.substr(p, c - p);
                if (m != "landing_target" && m != "vision_position_estimate")
                    throw InvalidArgument("unknown message '" + m + "'");
                p = c + 1;
            }
        }));
    app.add_option("--json", o.json, "JSON Lines per frame to FILE, or - for stdout");
    app.add_option("--stats", o.stats_s, "statistics every N seconds (0: at exit only)")
        ->capture_default_str()
        ->check(zt::tools::range(0.0, 86400.0));
    app.add_option("--max-frames", o.max_frames, "stop after N processed frames")
        ->check(zt::tools::range(0, 2e9, true));
    app.add_option("--duration", o.duration_s, "stop after S seconds")
        ->check(zt::tools::range(0.0, 1e9));
    app.add_option("--timeout-ms", o.timeout_ms, "longest wait on the camera or the accelerator")
        ->capture_default_str()
        ->check(zt::tools::range(10, 60000, true));
}

// A parse error, told as coming from the configuration file when the file
// alone produces it: "FILE: key KEY: reason".
std::string explain(const CLI::ParseError& e, const std::string& config) {
    if (config.empty())
        return e.what();
    Options o2;
    auto app2 = zt::tools::make_app("zynqtag-track", "");
    define(*app2, o2);
    std::string what;
    try {
        const char* argv2[] = {"zynqtag-track", "--config", config.c_str()};
        app2->parse(3, const_cast<char**>(argv2));
        return e.what();  // the file parses: the error is on the command line
    } catch (const CLI::ParseError& e2) {
        what = e2.what();
    }
    static const char kExtra[] = "INI was not able to parse ";
    if (what.rfind(kExtra, 0) == 0)
        return config + ": key '" + what.substr(sizeof kExtra - 1) +
               "': no such option (the keys are the long option names, see --help)";
    if (what.rfind("--", 0) == 0)
        return config + ": key " + what.substr(2);
    return config + ": " + what;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    auto appp = zt::tools::make_app(
        "zynqtag-track",
        "zynqtag-track: AprilTags from a camera or video file to an autopilot (MAVLink 2) and "
        "JSON Lines");
    CLI::App& app = *appp;
    define(app, o);
    std::string config;
    for (int i = 1; i + 1 < argc; ++i)
        if (std::strcmp(argv[i], "--config") == 0)
            config = argv[i + 1];
    try {
        app.parse(argc, argv);
        if (o.source.empty())
            throw CLI::ValidationError("--source", "required: the camera or file to read");
        if (o.camera.empty() && o.calib.empty())
            throw CLI::ValidationError("--camera or --calib",
                                       "the camera is needed for poses (one of them is required)");
        if (o.tag_sizes.empty() && o.bundle.empty())
            throw CLI::ValidationError("--tag-size or --bundle",
                                       "tag sizes are needed for poses (one of them is required)");
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "zynqtag-track: %s\n", explain(e, config).c_str());
        std::fprintf(stderr, "Try 'zynqtag-track --help' for more information.\n");
        return 2;
    }
    o.quiet = zt::tools::quiet();
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    signal(SIGPIPE, SIG_IGN);
    try {
        Tracker t(o);
        return t.run();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "zynqtag-track: %s\n", e.what());
        return 1;
    }
}
