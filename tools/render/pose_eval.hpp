// Pose evaluation shared by tests/pose and `zynqtag-bench pose`: the thesis's
// Unity cases, randomized scenes, and three estimators on the same frames:
//   zynqtag  zynqtag's detector + zt::estimate_tag_pose
//   apriltag libapriltag's detector + its estimate_tag_pose
//   opencv   cv::solvePnP(SOLVEPNP_IPPE_SQUARE) on zynqtag's corners
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "zynqtag/camera.hpp"
#include "zynqtag/detector.hpp"
#include "zynqtag/image.hpp"
#include "zynqtag/pose.hpp"

namespace zt::eval {

constexpr double kUnityUnit = 0.0114;  // metres per Unity unit (thesis eq. 2.7)
constexpr double kThesisTagSize = 0.1;

struct ThesisCase {
    std::string table;                    // "6.14"
    double ux = 0, uy = 0, uz = 0;        // Unity camera position, units
    double pitch = 0, roll = 0, yaw = 0;  // Unity rotation, degrees
    std::array<double, 6> thesis{};       // its x, y, z (m), pitch, roll, yaw (deg)
};
std::vector<ThesisCase> load_thesis_cases(const std::string& path);  // throws IoError

struct Frame {
    Image<uint8_t> image;
    CameraModel cam;
    RigidPose gt;  // tag in camera
    std::string family = "tag36h11";
    int id = 0;
    double tag_size = 0.1;
};

// The thesis's scene: 640x480, 60 degree vertical FOV, tag36h11 id 0 of 0.1 m.
Frame render_thesis_case(const ThesisCase& c, int supersample = 8);

struct RandomOptions {
    bool noise = false;
    bool distortion = false;
    int supersample = 4;
};
// A random scene: distance 0.2..3 m, view angle up to 60 degrees, one of
// several intrinsics, optional noise and lens distortion. Draws until the tag
// lies inside the image and spans at least 20 pixels.
Frame render_random(std::mt19937& rng, const RandomOptions& opt);

struct Estimate {
    bool ok = false;
    RigidPose pose;                         // tag in camera
    CameraInTag cam;                        // thesis frames
    double t_err_m = 0;                     // |t - t_gt|
    double rot_err_deg = 0;                 // geodesic angle between R and R_gt
    std::array<double, 3> angle_err_deg{};  // |d pitch|, |d roll|, |d yaw| (thesis angles)
    double alt_ratio = 0;                   // zynqtag: alt error / best error
};
Estimate score(const RigidPose& est, const RigidPose& gt);

struct Methods {
    Estimate zt, at, cv;
};
Methods evaluate(const Frame& f, Detector& det);

// Rotation error above which a pose counts as an ambiguity flip.
constexpr double kFlipDeg = 5.0;

// Error statistics of one estimator over a set of frames.
struct Stats {
    std::vector<double> t_mm, rot_deg;
    int flips = 0;
    void add(const Estimate& e);
    double mean_t() const;
    double p95_t() const;
    double mean_r() const;
    double p95_r() const;
    double flip_rate() const;
};

// The randomized comparison: n frames cycling through (clean, noise,
// distortion, noise + distortion). Statistics over the frames where all three
// estimators have a pose (zynqtag's and OpenCV's share zynqtag's detection);
// the detection counts say how often each detector found the tag.
struct RandomReport {
    int frames = 0, zt_detected = 0, at_detected = 0, common = 0;
    Stats zt, at, cv;
};
RandomReport run_random(int n, uint32_t seed, Detector& det, int supersample = 4);

}  // namespace zt::eval
