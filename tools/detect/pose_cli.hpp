// The pose options of zynqtag-detect, kept out of main.cpp:
//   --tag-size M | ID=M | FAMILY:ID=M   tag size (metres across the border), repeatable
//   --camera fx,fy,cx,cy[,k1,k2,p1,p2[,k3]]  intrinsics, OpenCV's pixel convention
//   --calib FILE                         OpenCV calibration YAML/XML instead
//   --bundle FILE                        tag bundle layout: one pose from all its tags
// main.cpp calls add_options() on its CLI11 app, finish() after parsing,
// check_frame() before each frame, and adds json()/frame_json() to its output
// and draw() to its pictures.
#pragma once

#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli.hpp"
#include "output.hpp"

#include <zynqtag/camera.hpp>
#include <zynqtag/detector.hpp>
#include <zynqtag/pose.hpp>

namespace zt::cli {

class PoseCli {
  public:
    // --tag-size, --camera, --calib, --bundle in their own group of the help.
    void add_options(CLI::App& app);
    // Checks the combination and reads the files; `family` is the one of an
    // apriltag_ros tags.yaml (which names none). Throws zt::Error.
    void finish(const std::string& family = "tag36h11");
    bool enabled() const { return have_camera_; }

    // Throws IoError, before any work on the frame, when the calibration is
    // for another image size (one the file does not scale to, see camera.hpp).
    void check_frame(int width, int height) const;

    // Adds "pose" (and, when there is none, "pose_failure") to one
    // detection's record of a width x height frame; nothing when poses are off.
    void json(tools::Json& rec, const Detection& d, int width, int height) const;
    // Adds "bundle" to a frame's record (nothing without --bundle).
    void frame_json(tools::Json& rec, const std::vector<Detection>& dets, int width,
                    int height) const;
    // The distance camera - tag centre in metres, when the detection has a pose.
    std::optional<double> distance(const Detection& d, int width, int height) const;
    // Text lines for the human-readable listing.
    std::string text(const Detection& d, int width, int height) const;
    // Draws each posed tag's axes (x red, y green, z blue, half the tag size
    // long) and the bundle's, on a BGR picture.
    void draw(cv::Mat& bgr, const std::vector<Detection>& dets) const;

  private:
    double size_for(const Detection& d) const;  // 0 when unknown
    CameraModel camera_for(int width, int height) const;
    bool pose_of(const Detection& d, int width, int height, PoseResult& out,
                 std::string& why) const;

    bool have_camera_ = false;
    std::string camera_spec_, calib_path_, bundle_path_;
    std::vector<std::string> size_specs_;
    CameraModel cam_;
    double default_size_ = 0;
    std::map<int, double> id_size_;
    std::map<std::pair<std::string, int>, double> family_id_size_;
    Bundle bundle_;
    std::string family_;
    bool have_bundle_ = false;
};

}  // namespace zt::cli
