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

    // Rolling shutter: rows are exposed one after the other while the tags
    // move sideways in the image, so the tags at row v are shifted right by
    // rolling_px * (v - (H-1)/2) / H (a shear; the ground truth follows it).
    // Clutter, occluders and the background stay put.
    double rolling_px = 0;

    // Effects, applied in this order after sampling:
    std::vector<Polygon> shadows;          // gray = gain (0..1) of what lies under it
    double illum_gx = 0, illum_gy = 0;     // gain = 1 + gx*(u-W/2)/W + gy*(v-H/2)/H
    double vignette = 0;                   // gain 1 - vignette * (r / half diagonal)^2
    double motion_px = 0, motion_deg = 0;  // linear motion blur: length (px), direction
    double blur_sigma = 0;                 // Gaussian blur (defocus), pixels
    // Sensor noise, Gaussian: variance noise_sigma^2 (read noise) + shot_noise * level
    // (shot noise, level in gray levels: shot_noise = gray levels per photo-electron).
    double noise_sigma = 0;
    double shot_noise = 0;
    uint32_t seed = 1;     // for the noise
    int jpeg_quality = 0;  // 1..100: the 8-bit image goes through JPEG at this quality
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

// Adds `n` tags of `family` at random: sides of min_px..max_px pixels (log-uniform,
// as a fronto-parallel tag at that distance would have), tilted up to
// max_tilt_deg about a random axis, spun at random, each wholly inside the
// image and apart from the others (no overlap of the tags with their margins).
// Ids are distinct while the family has enough, drawn from `ids` if given.
// The tags are 0.1 m (TagSpec::size) with `margin` cells of paper. Returns how
// many were placed (fewer when the frame is full). Deterministic for a seed.
int add_random_tags(Scene& s, const std::string& family, int n, double min_px, double max_px,
                    double max_tilt_deg, uint32_t seed, const std::vector<int>& ids = {},
                    double margin = 1);

// Adds `n` random gray squares (8 px to a quarter of the smaller image side,
// any angle) to the clutter drawn under the tags (zynqtag-render --clutter).
void add_clutter(Scene& s, int n, uint32_t seed);

// Adds to every tag of the scene `per_tag` occluders that cross its sides: bars
// `width_cells` wide, perpendicular to a side chosen at random, at a random place
// at least 1.5 cells from the corners, reaching from one cell outside the border
// to the border's inner edge. The side gets a gap; no data cell is covered, so
// the tag stays decodable. gray: their level (white: glare; dark: a wire).
void add_side_occluders(Scene& s, int per_tag, double gray, uint32_t seed,
                        double width_cells = 0.6);

// Ground truth as one JSON object (the zynqtag-render --json format).
std::string truth_json(const Scene& scene, const Rendered& r, const std::string& image_path);

// Writes PGM (by extension .pgm) or PNG/anything OpenCV writes. Throws IoError.
void write_image(const std::string& path, const Image<uint8_t>& image);

}  // namespace zt::render
