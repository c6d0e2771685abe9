// libapriltag's detector and pose as the reference for tests and benches (host
// only).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "zynqtag/camera.hpp"
#include "zynqtag/image.hpp"

namespace zt::testing {

struct RefDetection {
    std::string family;
    int id = 0;
    int hamming = 0;
    double margin = 0;
    std::array<std::array<double, 2>, 4> corners;  // apriltag 3's order and convention
    std::array<double, 2> center;
    // apriltag 3's estimate_tag_pose() (apriltag_detect_pose only).
    bool has_pose = false;
    std::array<double, 9> R{};  // tag in camera, row-major
    std::array<double, 3> t{};
    double pose_error = 0;  // its object-space error
};

// Runs apriltag 3 (quad_sigma 0, refine_edges on, 1 thread, the given
// quad_decimate) with one family on an 8-bit image.
std::vector<RefDetection> apriltag_detect(const Image<uint8_t>& img, const std::string& family,
                                          double quad_decimate = 1.0);

// The same, plus estimate_tag_pose() on each detection. The camera model is in
// OpenCV's pixel convention; apriltag 3 gets cx + 0.5, cy + 0.5 (its own). With
// distortion, apriltag 3 (which has no distortion model) gets its corners
// undistorted into the ideal pinhole and the homography recomputed from them,
// as a user who undistorts before estimate_tag_pose would.
std::vector<RefDetection> apriltag_detect_pose(const Image<uint8_t>& img, const std::string& family,
                                               double tag_size, const CameraModel& cam,
                                               double quad_decimate = 1.0);

}  // namespace zt::testing
