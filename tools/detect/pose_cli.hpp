// The pose options of zynqtag-detect (issue 8), kept out of main.cpp:
//   --tag-size M | ID=M | FAMILY:ID=M   tag size (metres across the border), repeatable
//   --camera fx,fy,cx,cy[,k1,k2,p1,p2[,k3]]  intrinsics, OpenCV's pixel convention
//   --calib FILE                         OpenCV calibration YAML/XML instead
//   --bundle FILE                        tag bundle layout: one pose from all its tags
// main.cpp calls parse_option() for each argument it does not know, finish()
// after parsing, and adds json()/frame_json() to its output and draw() to its
// pictures.
#pragma once

#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include <zynqtag/camera.hpp>
#include <zynqtag/detector.hpp>
#include <zynqtag/pose.hpp>

namespace zt::cli {

class PoseCli {
  public:
    static const char* usage();

    // Consumes argv[i] (and its value, advancing i) when it is a pose option.
    // Throws InvalidArgument for a bad value.
    bool parse_option(int argc, char** argv, int& i);
    // Checks the combination and reads the files. Throws zt::Error.
    void finish();
    bool enabled() const { return have_camera_; }

    // ", \"pose\": {...}" for one detection of a width x height frame (empty
    // when poses are off; "\"pose\": null, \"pose_failure\": ..." when the
    // detection has no size or its corners are degenerate).
    std::string json(const Detection& d, int width, int height) const;
    // ", \"bundle\": {...}" for a frame (empty without --bundle).
    std::string frame_json(const std::vector<Detection>& dets, int width, int height) const;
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
    CameraModel cam_;
    double default_size_ = 0;
    std::map<int, double> id_size_;
    std::map<std::pair<std::string, int>, double> family_id_size_;
    Bundle bundle_;
    bool have_bundle_ = false;
};

}  // namespace zt::cli
