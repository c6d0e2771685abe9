// 6-DoF pose of AprilTags and tag bundles from detected corners (docs/pose.md).
//
// Frames. apriltag 3's: the camera looks along +z, x right, y down; a tag's
// frame has its origin at the tag centre, x right and y down as printed, z into
// the tag. A pose (R, t) maps object to camera coordinates, X_cam = R X + t, so
// results compare directly with apriltag 3's estimate_tag_pose().
//
// Method. Corners are undistorted to normalized coordinates; IPPE (Collins and
// Bartoli, "Infinitesimal Plane-based Pose Estimation", IJCV 2014) gives both
// minima of the planar problem in closed form; each is refined by
// Levenberg-Marquardt on SO(3) x R^3 minimizing the reprojection error in
// pixels through the full camera model (distortion included). The better is
// returned, the other stays in `alt` with its error, so a caller sees when the
// pose is ambiguous (the two errors are close).
//
// Corner pixel convention: apriltag 3's (the centre of the top-left pixel is
// (0.5, 0.5)), as zynqtag's detector reports them; the camera model is in
// OpenCV's (camera.hpp) and the conversion is done here.
//
// Memory. The estimators keep their scratch space per thread, kept from call
// to call: after the first calls on a thread (and once the largest point set
// or bundle has been seen), a pose makes no heap allocation. The try_ calls
// report a failure without an exception, so a frame loop that meets one every
// frame (no tag of the bundle in view, a tag too small) allocates nothing
// either; the throwing calls allocate their exception.
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "zynqtag/camera.hpp"
#include "zynqtag/export.h"

namespace zt {

using Vec2 = std::array<double, 2>;
using Vec3 = std::array<double, 3>;
using Mat3 = std::array<double, 9>;  // row-major

struct ZT_EXPORT RigidPose {
    Mat3 R{1, 0, 0, 0, 1, 0, 0, 0, 1};
    Vec3 t{0, 0, 0};
    RigidPose inverse() const;
};

struct ZT_EXPORT PoseSolution {
    RigidPose pose;    // object (tag or bundle) in the camera frame
    double error = 0;  // RMS reprojection error over the corners, pixels
    bool valid = false;
};

struct ZT_EXPORT PoseOptions {
    bool refine = true;       // LM refinement (false: IPPE alone)
    int max_iterations = 40;  // LM iterations per minimum
    // Corner noise assumed for the covariance (pixels, 1 sigma per coordinate).
    double corner_sigma_px = 0.1;
};

struct ZT_EXPORT PoseResult {
    PoseSolution best;
    // The other planar minimum, refined. Invalid when it does not exist (it
    // converged onto `best`, or lies behind the camera).
    PoseSolution alt;
    // Covariance of `best`, 6 x 6 row-major, parameters (w, t): w a rotation
    // vector (rad) that left-multiplies R (camera frame), t in metres. From the
    // Gauss-Newton normal matrix at the optimum with corner_sigma_px.
    std::array<double, 36> covariance{};
    int iterations = 0;  // LM iterations spent on `best`
    // alt.error / best.error (infinity without alt): near 1 means ambiguous.
    double ambiguity_ratio() const;
};

// One square tag. corners: the detector's four corners, apriltag 3's order and
// pixel convention; tag_size: metres across the border (apriltag 3's tagsize).
// Throws InvalidArgument for a bad size, non-finite, collinear, tiny or
// non-convex corners, corners outside the image (when cam.width/height are
// set) or outside the camera model's valid field, and a bad camera model.
ZT_EXPORT PoseResult estimate_tag_pose(const std::array<Vec2, 4>& corners, double tag_size,
                                       const CameraModel& cam, const PoseOptions& opt = {});
// The same without exceptions: false when there is no pose, with the reason
// (the exception's message) in *why when given, valid until the next pose on
// this thread.
ZT_EXPORT bool try_estimate_tag_pose(const std::array<Vec2, 4>& corners, double tag_size,
                                     const CameraModel& cam, const PoseOptions& opt,
                                     PoseResult& out, const char** why = nullptr);

// Any object points (metres, object frame) with their image points (apriltag
// 3's pixel convention), at least 4. Points on one plane use IPPE for the
// start; a non-planar set starts from the planar subsets given in `groups`
// (each a list of 4 or more point indices on one plane, e.g. one tag each).
ZT_EXPORT PoseResult estimate_pose(const std::vector<Vec3>& object, const std::vector<Vec2>& image,
                                   const CameraModel& cam, const PoseOptions& opt = {},
                                   const std::vector<std::vector<int>>& groups = {});

// Reprojection residuals' RMS (pixels) of a pose.
ZT_EXPORT double reprojection_rms(const RigidPose& pose, const std::vector<Vec3>& object,
                                  const std::vector<Vec2>& image, const CameraModel& cam);

// The object corners of a square tag of that size, in apriltag 3's order:
// (-s/2, s/2, 0), (s/2, s/2, 0), (s/2, -s/2, 0), (-s/2, -s/2, 0).
ZT_EXPORT std::array<Vec3, 4> tag_object_corners(double tag_size);

// ---- The camera in the tag frame, as the thesis's tables give it ----------
//
// The thesis (../shared/seed, section 2.3) reports, from Kaess's AprilTags C++
// library: the tag's position in a camera frame with x forward, y left, z up,
// i.e. (t_z, -t_x, -t_y) of apriltag 3's t; and pitch, roll, yaw of the camera
// relative to looking at the tag squarely, derived from Unity's rotation
// (Z, then X, then Y, left-handed) through Table 2.3's mapping. With S =
// diag(1, -1, 1) (Unity's y up <-> the tag frame's y down) and the camera's
// orientation in the tag frame R_c = R^T:
//     S R_c S = Ry(-yaw) Rx(pitch) Rz(-roll)      (Unity's Ry(y) Rx(x) Rz(z))
// so thesis pitch = Unity pitch, roll = -Unity roll, yaw = -Unity yaw, the
// signs the thesis's single-axis cases show (Tables 6.11 to 6.13).
struct ZT_EXPORT CameraInTag {
    RigidPose pose;     // camera in the tag frame: t is the camera's position
    Vec3 thesis_xyz{};  // (t_z, -t_x, -t_y), metres
    double pitch_deg = 0, roll_deg = 0, yaw_deg = 0;
};
ZT_EXPORT CameraInTag camera_in_tag(const RigidPose& tag_in_camera);
// The tag's pose in the camera frame for a camera at Unity position (x, y, z)
// (units of `unit_m` metres) with Unity Euler angles (degrees) looking at a
// tag at the origin facing -z (the thesis's scene).
ZT_EXPORT RigidPose tag_pose_from_unity(double x, double y, double z, double pitch_deg,
                                        double yaw_deg, double roll_deg, double unit_m);

// ---- Bundles ----------------------------------------------------------------
//
// Tags with known poses on one rigid body (a landing pad). Layout file: one
// tag per line, '#' comments:
//     FAMILY ID SIZE X Y Z [RX RY RZ]
// SIZE metres, (X, Y, Z) the tag centre in the bundle frame (metres), (RX, RY,
// RZ) the tag frame's rotation in the bundle frame as a rotation vector in
// degrees (omitted: aligned with the bundle frame, i.e. all tags on the
// bundle's z = 0 plane).
struct ZT_EXPORT BundleTag {
    std::string family;
    int id = 0;
    double size = 0;
    RigidPose pose;  // tag frame -> bundle frame
};
struct ZT_EXPORT Bundle {
    std::vector<BundleTag> tags;
    const BundleTag* find(const std::string& family, int id) const;
    const BundleTag* find(const char* family, int id) const;  // no std::string made
};
// read_bundle and parse_bundle also take apriltag_ros's tags.yaml (below):
// its bundle named `bundle_name`, or its only one when that is empty; tags.yaml
// names no family (apriltag_ros sets one per node), so its tags get `family`.
ZT_EXPORT Bundle read_bundle(const std::string& path, const std::string& bundle_name = "",
                             const std::string& family = "tag36h11");  // IoError, InvalidArgument
ZT_EXPORT Bundle parse_bundle(const std::string& text, const std::string& name,
                              const std::string& bundle_name = "",
                              const std::string& family = "tag36h11");  // InvalidArgument

// apriltag_ros's tags.yaml: standalone_tags [{id, size}] and tag_bundles
// [{name, layout: [{id, size, x, y, z, qw, qx, qy, qz}]}], flow or block style;
// the layout pose is the tag frame in the bundle frame (quaternion w first).
struct ZT_EXPORT AprilTagRosTags {
    std::vector<std::pair<int, double>> standalone;  // id, size (metres)
    std::vector<std::pair<std::string, Bundle>> bundles;
};
ZT_EXPORT bool is_apriltag_ros_tags(const std::string& text);
ZT_EXPORT AprilTagRosTags parse_apriltag_ros_tags(const std::string& text, const std::string& name,
                                                  const std::string& family = "tag36h11");

struct ZT_EXPORT BundleObservation {
    std::string family;
    int id = 0;
    std::array<Vec2, 4> corners;  // apriltag 3's order and convention
};
// One pose of the bundle frame in the camera frame from every observed tag of
// the bundle (others are ignored). Throws InvalidArgument when none is in it.
ZT_EXPORT PoseResult estimate_bundle_pose(const Bundle& bundle,
                                          const std::vector<BundleObservation>& seen,
                                          const CameraModel& cam, const PoseOptions& opt = {},
                                          int* used = nullptr);
// The same over seen[0 .. n) without exceptions: false when there is no pose,
// with the reason in *why as try_estimate_tag_pose. A caller that keeps its
// observations in place frame after frame (assigning, not re-creating, their
// family strings) allocates nothing for them either.
ZT_EXPORT bool try_estimate_bundle_pose(const Bundle& bundle, const BundleObservation* seen,
                                        std::size_t n, const CameraModel& cam,
                                        const PoseOptions& opt, PoseResult& out,
                                        int* used = nullptr, const char** why = nullptr);

}  // namespace zt
