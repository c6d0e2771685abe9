// The pose estimator's insides shared by pose.cpp, bundle.cpp, camera.cpp and
// the C API: the per-thread scratch space that keeps frame after frame free of
// heap allocations (every vector is cleared, never shrunk), and failures as
// messages formatted into a fixed buffer, so the non-throwing calls
// (try_estimate_*) allocate nothing on failure either.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

#include "zynqtag/pose.hpp"

namespace zt::pose_detail {

// Why there is no pose: the message the throwing calls carry in their
// InvalidArgument.
struct Failure {
    char text[1024] = {};  // room for any message, two %f of 1e308 included
    void set(const char* fmt, ...) __attribute__((format(printf, 2, 3)));
};

// False with the reason when the camera model is unusable (CameraModel::validate's rules).
bool check_camera(const CameraModel& cam, Failure& why);

using Mat6 = Eigen::Matrix<double, 6, 6>;

struct Solution {
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    double rms = std::numeric_limits<double>::infinity();
    int iters = 0;
    Mat6 JtJ = Mat6::Zero();
};

struct Work {
    // the problem: object points, observations in pixels (OpenCV's
    // convention) and undistorted normalized
    std::vector<Eigen::Vector3d> X;
    std::vector<Eigen::Vector2d> m, xn;
    // one planar subset's points in its own plane frame, and their rays
    std::vector<Eigen::Vector2d> P, p;
    std::vector<Eigen::Vector3d> Xl;
    std::vector<int> all;
    std::vector<std::pair<Eigen::Matrix3d, Eigen::Vector3d>> starts;
    std::vector<std::pair<double, std::size_t>> order;
    std::vector<Solution> sols;
    // a caller's input gathered: points and planar groups (group k is
    // group_index[group_end[k-1] .. group_end[k]))
    std::vector<Vec3> obj;
    std::vector<Vec2> img;
    std::vector<int> group_index;
    std::vector<std::size_t> group_end;
    Failure failure;
};

// This thread's scratch space.
Work& thread_work();

// The pose of n object points seen at the image points (apriltag 3's pixel
// convention), with ngroups planar groups for a non-planar set. Uses w's
// scratch vectors (not obj, img, group_index, group_end, which may hold the
// input). False with the reason in why when there is no pose.
bool solve(const Vec3* object, const Vec2* image, std::size_t n, const int* group_index,
           const std::size_t* group_end, std::size_t ngroups, const CameraModel& cam,
           const PoseOptions& opt, Work& w, PoseResult& out, Failure& why);

}  // namespace zt::pose_detail
