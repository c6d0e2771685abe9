// zt_render: renders AprilTags of any libapriltag family into a synthetic
// camera image with exact ground truth. Used by zynqtag-render, the tests and
// the benchmarks (host only: it needs libapriltag for the families' bits).
//
// Geometry. A tag is a plane; its frame is apriltag 3's: origin at the tag
// centre, x to the right and y down as the tag is printed, z into the tag. Its
// pose (R, t) maps tag to camera coordinates, X_cam = R X_tag + t; the camera
// looks along +z with x right and y down. `size` is the side of the square at
// the family's width_at_border (apriltag 3's tagsize), in metres.
//
// Sampling. Every output pixel is the mean of a fixed S x S grid of
// sub-samples; each sub-sample is mapped through the inverse camera model
// (undistortion) to a ray, intersected with the tag planes, and looks up the
// tag's texture (apriltag_to_image()), which is piecewise constant per cell, so
// the result converges to the exact pixel integral as S grows.
//
// Pixel convention: the camera model's is OpenCV's (centre of the top-left
// pixel at (0, 0)). The ground-truth corners are written in apriltag 3's
// convention (centre of the top-left pixel at (0.5, 0.5)), the one its detector
// and zynqtag's report, so they compare directly; `corners_opencv` has both.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "zynqtag/camera.hpp"
#include "zynqtag/image.hpp"

namespace zt::render {

struct Pose {
    std::array<double, 9> R{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major, tag -> camera
    std::array<double, 3> t{0, 0, 1};                    // metres
};

// R from a rotation vector (axis * angle, radians), Rodrigues' formula.
std::array<double, 9> rotation_from_rvec(double rx, double ry, double rz);

struct TagSpec {
    std::string family = "tag36h11";
    int id = 0;
    double size = 0.1;  // metres, across the width_at_border square
    Pose pose;
    // Paper around the tag's outermost cells, in cells, drawn in `white`.
    double margin = 0;
};

// A polygon in pixel coordinates (OpenCV convention), filled with one gray
// level: occluders (drawn over tags) and clutter (under them).
struct Polygon {
    std::vector<std::array<double, 2>> points;
    double gray = 0;
};

struct Scene {
    CameraModel camera;  // width/height give the image size
    std::vector<TagSpec> tags;

    double background = 128;       // gray level where no tag or clutter is
    std::string background_image;  // optional picture (any OpenCV format), resized to fit
    std::vector<Polygon> clutter;
    std::vector<Polygon> occluders;

    double black = 0, white = 255;  // levels of the tag's black and white cells
    int supersample = 8;            // S: S x S sub-samples per pixel

    // Effects, applied in this order after sampling:
    double illum_gx = 0, illum_gy = 0;     // gain = 1 + gx*(u-W/2)/W + gy*(v-H/2)/H
    double motion_px = 0, motion_deg = 0;  // linear motion blur: length (px), direction
    double blur_sigma = 0;                 // Gaussian blur, pixels
    double noise_sigma = 0;                // additive Gaussian noise, gray levels
    uint32_t seed = 1;                     // for the noise
};

struct TagTruth {
    std::string family;
    int id = 0;
    double size = 0;
    // apriltag 3's corner order: (-1, 1), (1, 1), (1, -1), (-1, -1) in its tag
    // coordinates (x right, y down), i.e. bottom-left, bottom-right, top-right,
    // top-left of the printed tag; counter-clockwise in the image.
    std::array<std::array<double, 2>, 4> corners;         // apriltag 3's pixel convention
    std::array<std::array<double, 2>, 4> corners_opencv;  // OpenCV's
    std::array<double, 2> center;                         // apriltag 3's convention
    Pose pose;                                            // tag in camera frame
    Pose camera_pose;                                     // camera in tag frame (R^T, -R^T t)
    bool in_image = false;  // the whole tag (all of its cells) projects inside the image
    bool occluded = false;  // an occluder overlaps the tag's projection
    bool facing = false;    // the camera sees the printed side
};

struct Rendered {
    Image<uint8_t> image;
    std::vector<TagTruth> truth;
};

// Throws zt::InvalidArgument for an unknown family, an id out of range, a
// non-positive size or image size, or a bad camera model.
Rendered render(const Scene& scene);

// The families libapriltag ships, by name.
std::vector<std::string> family_names();

struct FamilyInfo {
    int ncodes = 0;
    int width_at_border = 0;  // cells across the border square (tag size)
    int total_width = 0;      // cells across the whole tag
    bool reversed_border = false;
};
FamilyInfo family_info(const std::string& name);  // throws InvalidArgument

// Ground truth as one JSON object (the zynqtag-render --json format).
std::string truth_json(const Scene& scene, const Rendered& r, const std::string& image_path);

// Writes PGM (by extension .pgm) or PNG/anything OpenCV writes. Throws IoError.
void write_image(const std::string& path, const Image<uint8_t>& image);

}  // namespace zt::render
