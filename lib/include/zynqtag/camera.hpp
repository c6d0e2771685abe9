// The camera model shared by the pose estimator and the renderer: a pinhole with
// OpenCV's radial-tangential ("plumb bob") distortion k1, k2, p1, p2, k3, or
// the equidistant fisheye model (OpenCV's cv::fisheye, ROS's "equidistant",
// Kannala-Brandt) with k1..k4.
//
// Pixel convention: OpenCV's. The centre of the top-left pixel is (0, 0), so
// fx, fy, cx, cy and the distortion coefficients of an OpenCV calibration are
// used as they are. apriltag 3 reports corners in a convention where the
// centre of the top-left pixel is (0.5, 0.5) (see docs/pose.md, verified
// against libapriltag's detector on renders); kApriltagPixelOffset converts.
#pragma once

#include <string>

#include <zynqtag/export.h>

namespace zt {

// Add to an OpenCV-convention pixel coordinate to get apriltag 3's.
constexpr double kApriltagPixelOffset = 0.5;

struct ZT_EXPORT Distortion {
    enum class Model {
        RadialTangential,  // OpenCV's default, ROS "plumb_bob": k1, k2, p1, p2, k3
        Equidistant,       // cv::fisheye, ROS "equidistant": theta_d = theta (1 + k1 theta^2
                           // + k2 theta^4 + k3 theta^6 + k4 theta^8), r = theta_d; p1, p2 unused
    };
    Model model = Model::RadialTangential;
    double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0, k4 = 0;
    // False for a plain pinhole (the equidistant model always bends).
    bool any() const {
        return model != Model::RadialTangential || k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0 ||
               k3 != 0;
    }
    static const char* name(Model m);  // "plumb_bob", "equidistant"
};

struct ZT_EXPORT CameraModel {
    double fx = 0, fy = 0;  // focal lengths, pixels
    double cx = 0, cy = 0;  // principal point, pixels (OpenCV convention)
    Distortion dist;
    int width = 0, height = 0;  // image size when known, 0 otherwise

    // Throws InvalidArgument unless fx, fy > 0 and all values are finite.
    void validate() const;

    // Normalized image coordinates (X/Z, Y/Z) to distorted normalized ones.
    void distort(double x, double y, double& xd, double& yd) const;
    // d(xd, yd) / d(x, y) of distort(), row-major 2 x 2.
    void distort_jacobian(double x, double y, double J[4]) const;
    // Normalized (undistorted) coordinates to pixels, distortion applied.
    void project(double x, double y, double& u, double& v) const;
    // Pixels to undistorted normalized coordinates (Newton iteration on the
    // distortion). Returns false when it does not converge (far outside the
    // calibrated field), leaving the last iterate in x, y.
    bool unproject(double u, double v, double& x, double& y) const;

    // "fx,fy,cx,cy[,k1,k2,p1,p2[,k3]]" (the --camera option), or
    // "equidistant:fx,fy,cx,cy,k1,k2,k3,k4" for a fisheye. Throws InvalidArgument.
    static CameraModel parse(const std::string& spec);
    // A distortion-free pinhole for a W x H image with the given vertical field
    // of view, principal point at the image centre (Unity's camera).
    static CameraModel from_vertical_fov(int width, int height, double vfov_deg);
};

// Reads camera_matrix and distortion_coefficients (and image_width/height when
// present) from an OpenCV FileStorage file, YAML or XML, as written by
// cv::FileStorage or OpenCV's calibration sample, or from a ROS camera_info
// YAML (camera_calibration's ost.yaml): distortion_model plumb_bob,
// rational_polynomial (when its extra terms are 0) or equidistant; any other
// model is refused by name. ROS's binning_x/binning_y and roi scale and crop
// the calibration to the images the camera driver delivers (as ROS's
// image_geometry does: K divided by the binning after the roi offset), and
// width/height become that size. Throws IoError when the file cannot be read
// and InvalidArgument when it is not a usable calibration.
ZT_EXPORT CameraModel read_opencv_calibration(const std::string& path);
// The same from the file's text; `name` is used in messages.
ZT_EXPORT CameraModel parse_opencv_calibration(const std::string& text, const std::string& name);

}  // namespace zt
