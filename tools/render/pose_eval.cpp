#include "pose_eval.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <sstream>

#include "apriltag_ref.hpp"
#include "render.hpp"
#include "zynqtag/error.hpp"

namespace zt::eval {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::array<double, 9> mul(const std::array<double, 9>& A, const std::array<double, 9>& B) {
    std::array<double, 9> C{};
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k)
                C[3 * r + c] += A[3 * r + k] * B[3 * k + c];
    return C;
}

double wrap180(double a) {
    while (a > 180)
        a -= 360;
    while (a < -180)
        a += 360;
    return a;
}

}  // namespace

std::vector<ThesisCase> load_thesis_cases(const std::string& path) {
    std::ifstream f(path);
    if (!f)
        throw IoError(path + ": cannot open the thesis cases");
    std::vector<ThesisCase> v;
    std::string line;
    while (std::getline(f, line)) {
        if (line.empty() || line[0] == '#')
            continue;
        std::istringstream ls(line);
        ThesisCase c;
        ls >> c.table >> c.ux >> c.uy >> c.uz >> c.pitch >> c.roll >> c.yaw;
        for (double& x : c.thesis)
            ls >> x;
        if (!ls)
            throw InvalidArgument(path + ": bad line '" + line + "'");
        v.push_back(c);
    }
    return v;
}

Frame render_thesis_case(const ThesisCase& c, int supersample) {
    Frame f;
    f.cam = CameraModel::from_vertical_fov(640, 480, 60);
    f.gt = tag_pose_from_unity(c.ux, c.uy, c.uz, c.pitch, c.yaw, c.roll, kUnityUnit);
    f.tag_size = kThesisTagSize;
    render::Scene s;
    s.camera = f.cam;
    render::TagSpec t;
    t.family = f.family;
    t.id = f.id;
    t.size = f.tag_size;
    t.pose.R = f.gt.R;
    t.pose.t = f.gt.t;
    s.tags.push_back(t);
    s.supersample = supersample;
    s.background = 128;
    f.image = render::render(s).image;
    return f;
}

Frame render_random(std::mt19937& rng, const RandomOptions& opt) {
    std::uniform_real_distribution<double> U(0, 1);
    struct Intr {
        int w, h;
        double fx, fy;
    };
    const Intr kIntr[] = {{640, 480, 415.7, 415.7},
                          {640, 480, 600, 600},
                          {1280, 720, 900, 905},
                          {752, 480, 460, 460}};
    for (int attempt = 0; attempt < 1000; ++attempt) {
        const Intr& in = kIntr[static_cast<std::size_t>(U(rng) * 4) % 4];
        Frame f;
        f.cam.fx = in.fx;
        f.cam.fy = in.fy;
        f.cam.cx = in.w / 2.0 - 0.5 + (U(rng) - 0.5) * 20;
        f.cam.cy = in.h / 2.0 - 0.5 + (U(rng) - 0.5) * 20;
        f.cam.width = in.w;
        f.cam.height = in.h;
        if (opt.distortion) {
            f.cam.dist.k1 = -0.25 + 0.2 * U(rng);
            f.cam.dist.k2 = 0.05 + 0.05 * U(rng);
            f.cam.dist.p1 = (U(rng) - 0.5) * 0.002;
            f.cam.dist.p2 = (U(rng) - 0.5) * 0.002;
        }
        f.id = static_cast<int>(U(rng) * 500);
        const double dist = 0.2 + 2.8 * U(rng);
        // View angle (between the optical ray and the tag normal) up to 60 deg
        // about a random axis in the tag plane, random spin in the plane.
        const double view = 60 * std::sqrt(U(rng)) * kPi / 180, axis = 2 * kPi * U(rng);
        const double spin = 2 * kPi * U(rng);
        const auto Rv = render::rotation_from_rvec(view * std::cos(axis), view * std::sin(axis), 0);
        const auto Rs = render::rotation_from_rvec(0, 0, spin);
        f.gt.R = mul(Rv, Rs);
        // Somewhere in the field of view.
        const double u = in.w * (0.15 + 0.7 * U(rng)), v = in.h * (0.15 + 0.7 * U(rng));
        double x, y;
        f.cam.unproject(u, v, x, y);
        const double n = std::sqrt(x * x + y * y + 1);
        f.gt.t = {x / n * dist, y / n * dist, 1 / n * dist};
        render::Scene s;
        s.camera = f.cam;
        render::TagSpec t;
        t.id = f.id;
        t.size = f.tag_size;
        t.pose.R = f.gt.R;
        t.pose.t = f.gt.t;
        t.margin = 1;
        s.tags.push_back(t);
        s.supersample = opt.supersample;
        s.background = 60 + 120 * U(rng);
        if (opt.noise) {
            s.noise_sigma = 1 + 3 * U(rng);
            s.blur_sigma = 0.3 + 0.5 * U(rng);
        }
        s.seed = static_cast<uint32_t>(U(rng) * 1e9);
        // Check the size and placement on a tiny render (the ground truth does
        // not depend on the image size) before paying for the real one.
        render::Rendered probe;
        {
            render::Scene q = s;
            q.camera.width = 16;
            q.camera.height = 16;
            q.supersample = 1;
            q.noise_sigma = q.blur_sigma = 0;
            probe = render::render(q);
        }
        const auto& c = probe.truth[0].corners;
        double side = 1e9;
        bool inside = probe.truth[0].facing;
        for (int k = 0; k < 4; ++k) {
            side = std::min(side,
                            std::hypot(c[k][0] - c[(k + 1) % 4][0], c[k][1] - c[(k + 1) % 4][1]));
            inside =
                inside && c[k][0] > 8 && c[k][1] > 8 && c[k][0] < in.w - 8 && c[k][1] < in.h - 8;
        }
        if (!inside || side < 20)
            continue;
        f.image = render::render(s).image;
        return f;
    }
    throw Error("render_random: no valid scene in 1000 draws");
}

Estimate score(const RigidPose& est, const RigidPose& gt) {
    Estimate e;
    e.ok = true;
    e.pose = est;
    e.cam = camera_in_tag(est);
    e.t_err_m = std::sqrt(std::pow(est.t[0] - gt.t[0], 2) + std::pow(est.t[1] - gt.t[1], 2) +
                          std::pow(est.t[2] - gt.t[2], 2));
    double tr = 0;
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k)
            tr += est.R[3 * k + r] * gt.R[3 * k + r];
    e.rot_err_deg = std::acos(std::clamp((tr - 1) / 2, -1.0, 1.0)) * 180 / kPi;
    const CameraInTag g = camera_in_tag(gt);
    e.angle_err_deg = {std::abs(wrap180(e.cam.pitch_deg - g.pitch_deg)),
                       std::abs(wrap180(e.cam.roll_deg - g.roll_deg)),
                       std::abs(wrap180(e.cam.yaw_deg - g.yaw_deg))};
    return e;
}

Methods evaluate(const Frame& f, Detector& det) {
    Methods m;
    const GrayView view = f.image.view();
    const auto& dets = det.detect(view);
    const Detection* d = nullptr;
    for (const auto& x : dets)
        if (x.id == f.id)
            d = &x;
    if (d) {
        std::array<Vec2, 4> c;
        for (int k = 0; k < 4; ++k)
            c[static_cast<std::size_t>(k)] = {d->corners[k][0], d->corners[k][1]};
        try {
            const PoseResult p = estimate_tag_pose(c, f.tag_size, f.cam);
            m.zt = score(p.best.pose, f.gt);
            m.zt.alt_ratio = p.ambiguity_ratio();
        } catch (const InvalidArgument&) {
        }
        // OpenCV on the same corners (its pixel convention: subtract 0.5).
        const double h = f.tag_size / 2;
        std::vector<cv::Point3d> obj = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
        std::vector<cv::Point2d> img;
        for (int k = 0; k < 4; ++k)
            img.emplace_back(d->corners[k][0] - kApriltagPixelOffset,
                             d->corners[k][1] - kApriltagPixelOffset);
        const cv::Mat K =
            (cv::Mat_<double>(3, 3) << f.cam.fx, 0, f.cam.cx, 0, f.cam.fy, f.cam.cy, 0, 0, 1);
        const cv::Mat D = (cv::Mat_<double>(1, 5) << f.cam.dist.k1, f.cam.dist.k2, f.cam.dist.p1,
                           f.cam.dist.p2, f.cam.dist.k3);
        cv::Mat rvec, tvec;
        if (cv::solvePnP(obj, img, K, D, rvec, tvec, false, cv::SOLVEPNP_IPPE_SQUARE)) {
            cv::Mat R;
            cv::Rodrigues(rvec, R);
            RigidPose p;
            for (int k = 0; k < 9; ++k)
                p.R[static_cast<std::size_t>(k)] = R.at<double>(k / 3, k % 3);
            for (int k = 0; k < 3; ++k)
                p.t[static_cast<std::size_t>(k)] = tvec.at<double>(k);
            m.cv = score(p, f.gt);
        }
    }
    for (const auto& a : testing::apriltag_detect_pose(f.image, f.family, f.tag_size, f.cam)) {
        if (a.id != f.id || !a.has_pose)
            continue;
        RigidPose p;
        p.R = a.R;
        p.t = a.t;
        m.at = score(p, f.gt);
    }
    return m;
}

void Stats::add(const Estimate& e) {
    t_mm.push_back(e.t_err_m * 1e3);
    rot_deg.push_back(e.rot_err_deg);
    flips += e.rot_err_deg > kFlipDeg ? 1 : 0;
}

namespace {
double mean(const std::vector<double>& v) {
    double s = 0;
    for (double x : v)
        s += x;
    return v.empty() ? 0 : s / static_cast<double>(v.size());
}
double p95(std::vector<double> v) {
    if (v.empty())
        return 0;
    std::sort(v.begin(), v.end());
    const std::size_t k =
        static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(v.size()))) - 1;
    return v[std::min(k, v.size() - 1)];
}
}  // namespace

double Stats::mean_t() const {
    return mean(t_mm);
}
double Stats::p95_t() const {
    return p95(t_mm);
}
double Stats::mean_r() const {
    return mean(rot_deg);
}
double Stats::p95_r() const {
    return p95(rot_deg);
}
double Stats::flip_rate() const {
    return t_mm.empty() ? 0 : static_cast<double>(flips) / static_cast<double>(t_mm.size());
}

RandomReport run_random(int n, uint32_t seed, Detector& det, int supersample) {
    RandomReport r;
    std::mt19937 rng(seed);
    for (int i = 0; i < n; ++i) {
        RandomOptions o;
        o.noise = (i & 1) != 0;
        o.distortion = (i & 2) != 0;
        o.supersample = supersample;
        const Frame f = render_random(rng, o);
        const Methods m = evaluate(f, det);
        ++r.frames;
        r.zt_detected += m.zt.ok ? 1 : 0;
        r.at_detected += m.at.ok ? 1 : 0;
        if (m.zt.ok && m.at.ok && m.cv.ok) {
            ++r.common;
            r.zt.add(m.zt);
            r.at.add(m.at);
            r.cv.add(m.cv);
        }
    }
    return r;
}

}  // namespace zt::eval
