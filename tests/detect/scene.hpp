// Test scenes for the detector until/unless zynqtag-render is used: a tag from
// libapriltag's apriltag_to_image() warped into the frame by a homography,
// anti-aliased by supersampling, with the exact ground-truth corners in
// apriltag 3's order and pixel convention (pixel (x, y) covers [x, x+1)).
#pragma once

#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

extern "C" {
#include <apriltag.h>
}

namespace zt_test {

using Corners = std::array<std::array<double, 2>, 4>;

// libapriltag's family of that name (zt::apriltag_family_of, kept for the process).
apriltag_family_t* family(const std::string& name);

// 3x3 homography mapping src[k] to dst[k].
cv::Matx33d homography(const std::array<cv::Point2d, 4>& src,
                       const std::array<cv::Point2d, 4>& dst);

struct TagPlacement {
    std::string family = "tag36h11";
    int id = 0;
    // image positions of the tag's (-1,1), (1,1), (1,-1), (-1,-1) border corners
    Corners corners;
};

// Corners of a tag of `side` pixels (border square) centred at (cx, cy),
// rotated by `rot` radians in the image, tilted by `tilt` radians about the
// axis at `tilt_axis` radians (a pinhole at distance 3 * side).
Corners place(double cx, double cy, double side, double rot, double tilt = 0, double tilt_axis = 0);

struct SceneOptions {
    int width = 640, height = 480;
    int supersample = 8;
    int background = 128;  // gray level, or < 0 for a random texture
    double noise_sigma = 0;
    double blur_sigma = 0;
    unsigned seed = 1;
};

// Renders the tags onto the background.
cv::Mat render(const std::vector<TagPlacement>& tags, const SceneOptions& o);

// Clutter without tags: random rectangles, squares with random inner
// patterns, lines and texture.
cv::Mat render_clutter(const SceneOptions& o);

}  // namespace zt_test
