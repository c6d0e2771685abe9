// zynqtag-detect's pose options end to end: a scene from zynqtag-render, poses
// from --camera, --calib (a file cv::FileStorage wrote) and --bundle, checked
// against the renderer's ground truth; bad options fail with a message.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#ifndef ZT_RENDER_BIN
#error "ZT_RENDER_BIN and ZT_DETECT_BIN must name the programs"
#endif

namespace {

std::string run(const std::string& cmd, int* status = nullptr) {
    std::string out;
    FILE* p = popen((cmd + " 2>&1").c_str(), "r");
    if (!p)
        return out;
    char buf[4096];
    std::size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0)
        out.append(buf, n);
    const int st = pclose(p);
    if (status)
        *status = st;
    return out;
}

// The numbers of the first JSON array after `key` from position `from`.
std::vector<double> array_after(const std::string& s, const std::string& key,
                                std::size_t from = 0) {
    std::vector<double> v;
    const std::size_t k = s.find(key, from);
    if (k == std::string::npos)
        return v;
    const std::size_t a = s.find('[', k), b = s.find(']', a);
    std::istringstream in(s.substr(a + 1, b - a - 1));
    std::string tok;
    while (std::getline(in, tok, ','))
        v.push_back(std::stod(tok));
    return v;
}

const std::string kDir = ::testing::TempDir();
const std::string kCamera = "520,515,318.5,241.25,-0.12,0.02,0.0005,-0.0003";

class PoseCli : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        int st = 0;
        const std::string out =
            run(std::string(ZT_RENDER_BIN) + " -o " + kDir + "cli_pose.png --camera " + kCamera +
                    " --tag tag36h11,3,0.08,0.03,-0.02,0.55,15,-25,40" +
                    " --tag tag36h11,4,0.08,-0.07,0.04,0.6,15,-25,40",
                &st);
        ASSERT_EQ(st, 0) << out;
        std::ifstream f(kDir + "cli_pose.json");
        std::stringstream ss;
        ss << f.rdbuf();
        truth_ = ss.str();
    }
    static std::string truth_;
};
std::string PoseCli::truth_;

TEST_F(PoseCli, CameraOptionGivesTheRenderedPose) {
    int st = 0;
    const std::string out = run(std::string(ZT_DETECT_BIN) + " --json --tag-size 0.08 --camera " +
                                    kCamera + " " + kDir + "cli_pose.png",
                                &st);
    ASSERT_EQ(st, 0) << out;
    const auto rec = nlohmann::json::parse(out);
    ASSERT_EQ(rec["detections"].size(), 2u) << out;
    for (const auto& d : rec["detections"]) {
        const std::string id = "\"id\": " + std::to_string(d["id"].get<int>());
        const std::size_t g = truth_.find(id);
        ASSERT_NE(g, std::string::npos) << out;
        const auto t = d["pose"]["t"].get<std::vector<double>>();
        const auto tg = array_after(truth_, "\"t\":", truth_.find("\"pose\"", g));
        ASSERT_EQ(t.size(), 3u);
        ASSERT_EQ(tg.size(), 3u);
        EXPECT_LT(std::hypot(t[0] - tg[0], t[1] - tg[1], t[2] - tg[2]), 2e-3) << out;
        EXPECT_TRUE(d["pose"]["error"].is_number()) << out;
        EXPECT_TRUE(d["pose"].contains("alt")) << out;
    }
}

TEST_F(PoseCli, CalibFileAndBundle) {
    const std::string calib = kDir + "cli_calib.xml";
    {
        cv::FileStorage fs(calib, cv::FileStorage::WRITE);
        fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 520, 0, 318.5, 0, 515, 241.25, 0, 0, 1);
        fs << "distortion_coefficients"
           << (cv::Mat_<double>(1, 5) << -0.12, 0.02, 0.0005, -0.0003, 0);
    }
    // Both tags lie in one plane of one body (same rotation), so a bundle of
    // them, in tag 3's frame, has tag 3's pose. Tag 4's centre in tag 3's frame:
    // R^T (t4 - t3).
    const auto R = array_after(truth_, "\"R\":", truth_.find("\"pose\"", truth_.find("\"id\": 3")));
    ASSERT_EQ(R.size(), 9u);
    const double d[3] = {-0.10, 0.06, 0.05};
    double p[3];
    for (int c = 0; c < 3; ++c)
        p[c] = R[c] * d[0] + R[3 + c] * d[1] + R[6 + c] * d[2];
    const std::string bundle = kDir + "cli_bundle.txt";
    std::ofstream(bundle) << "# two tags\ntag36h11 3 0.08 0 0 0\ntag36h11 4 0.08 " << p[0] << " "
                          << p[1] << " " << p[2] << "\n";
    int st = 0;
    const std::string out = run(std::string(ZT_DETECT_BIN) + " --json --calib " + calib +
                                    " --bundle " + bundle + " " + kDir + "cli_pose.png",
                                &st);
    ASSERT_EQ(st, 0) << out;
    const auto rec = nlohmann::json::parse(out);
    ASSERT_TRUE(rec.contains("bundle")) << out;
    EXPECT_EQ(rec["bundle"]["tags_used"], 2) << out;
    const auto t = rec["bundle"]["pose"]["t"].get<std::vector<double>>();
    const auto tg =
        array_after(truth_, "\"t\":", truth_.find("\"pose\"", truth_.find("\"id\": 3")));
    ASSERT_EQ(t.size(), 3u);
    EXPECT_LT(std::hypot(t[0] - tg[0], t[1] - tg[1], t[2] - tg[2]), 2e-3) << out;
}

TEST_F(PoseCli, BadOptionsFailWithAMessage) {
    const std::string img = " " + kDir + "cli_pose.png";
    const std::string bad_calib = kDir + "cli_bad.yaml";
    std::ofstream(bad_calib) << "this is not a calibration\n";
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"--tag-size 0 --camera 500,500,320,240", "positive"},
        {"--tag-size -0.1 --camera 500,500,320,240", "positive"},
        {"--tag-size 0.1", "camera"},
        {"--tag-size 0.1 --camera 500,500", "fx,fy,cx,cy"},
        {"--tag-size 0.1 --camera -5,500,320,240", "positive"},
        {"--tag-size 0.1 --calib " + bad_calib, "calibration"},
        {"--tag-size 0.1 --calib /nonexistent.yaml", "cannot open"},
        {"--bundle /nonexistent.txt --camera 500,500,320,240", "cannot open"},
    };
    for (const auto& [opts, what] : cases) {
        int st = 0;
        const std::string out = run(std::string(ZT_DETECT_BIN) + " --json " + opts + img, &st);
        EXPECT_NE(st, 0) << opts;
        EXPECT_NE(out.find(what), std::string::npos) << opts << ": " << out;
    }
}

}  // namespace

namespace {

// The pose of tag `id` of a zynqtag-detect --json run on `img` with `opts`.
std::vector<double> detected_t(const std::string& opts, const std::string& img, int id, int* status,
                               std::string* out) {
    *out = run(std::string(ZT_DETECT_BIN) + " --json " + opts + " " + img, status);
    std::vector<double> t;
    try {
        const auto rec = nlohmann::json::parse(out->substr(0, out->find('\n')));
        for (const auto& d : rec["detections"])
            if (d["id"] == id && d["pose"].is_object())
                t = d["pose"]["t"].get<std::vector<double>>();
        if (rec.contains("bundle") && rec["bundle"]["pose"].is_object() && id < 0)
            t = rec["bundle"]["pose"]["t"].get<std::vector<double>>();
    } catch (const nlohmann::json::exception&) {
    }
    return t;
}

double dist3(const std::vector<double>& a, const std::vector<double>& b) {
    return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

// The rendered truth of tag `id` (zynqtag-render's JSON).
std::vector<double> truth_t(const std::string& truth, int id) {
    return array_after(
        truth, "\"t\":", truth.find("\"pose\"", truth.find("\"id\": " + std::to_string(id))));
}

}  // namespace

TEST_F(PoseCli, CalibrationForAnotherSizeIsAnErrorBeforeAnyWork) {
    const std::string calib = kDir + "cli_calib_720p.yaml";
    {
        cv::FileStorage fs(calib, cv::FileStorage::WRITE);
        fs << "image_width" << 1280 << "image_height" << 720;
        fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 1040, 0, 637, 0, 1030, 362, 0, 0, 1);
    }
    int st = 0;
    std::string out;
    detected_t("--tag-size 0.08 --calib " + calib, kDir + "cli_pose.png", 3, &st, &out);
    EXPECT_EQ(WEXITSTATUS(st), 1) << out;
    EXPECT_NE(out.find("640x480 frame, but the calibration (" + calib + ") is for 1280x720"),
              std::string::npos)
        << out;
    EXPECT_EQ(out.find("\"detections\""), std::string::npos) << "detection ran: " << out;
}

TEST_F(PoseCli, RosCameraInfoFilesAreRead) {
    // camera_calibration's ost.yaml (plumb_bob)
    const std::string ost = kDir + "cli_ost.yaml";
    std::ofstream(ost) << "image_width: 640\nimage_height: 480\ncamera_name: narrow_stereo\n"
                          "camera_matrix:\n  rows: 3\n  cols: 3\n"
                          "  data: [520, 0, 318.5, 0, 515, 241.25, 0, 0, 1]\n"
                          "distortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n"
                          "  cols: 5\n  data: [-0.12, 0.02, 0.0005, -0.0003, 0]\n"
                          "rectification_matrix:\n  rows: 3\n  cols: 3\n"
                          "  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
                          "projection_matrix:\n  rows: 3\n  cols: 4\n"
                          "  data: [520, 0, 318.5, 0, 0, 515, 241.25, 0, 0, 0, 1, 0]\n";
    int st = 0;
    std::string out;
    auto t = detected_t("--tag-size 0.08 --calib " + ost, kDir + "cli_pose.png", 3, &st, &out);
    ASSERT_EQ(st, 0) << out;
    ASSERT_EQ(t.size(), 3u) << out;
    EXPECT_LT(dist3(t, truth_t(truth_, 3)), 2e-3) << out;

    // a CameraInfo message as `rostopic echo -p`/`ros2 topic echo` saves it, of
    // the full 1280x960 sensor, binned 2x2 by the driver: the 640x480 images
    const std::string msg = kDir + "cli_camera_info.yaml";
    std::ofstream(msg) << "header:\n  frame_id: camera\nheight: 960\nwidth: 1280\n"
                          "distortion_model: plumb_bob\n"
                          "D: [-0.12, 0.02, 0.0005, -0.0003, 0.0]\n"
                          "K: [1040.0, 0.0, 637.0, 0.0, 1030.0, 482.5, 0.0, 0.0, 1.0]\n"
                          "R: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]\n"
                          "P: [1040.0, 0.0, 637.0, 0.0, 0.0, 1030.0, 482.5, 0.0, 0.0, 0.0, 1.0, "
                          "0.0]\nbinning_x: 2\nbinning_y: 2\nroi:\n  x_offset: 0\n  y_offset: 0\n"
                          "  height: 0\n  width: 0\n  do_rectify: false\n";
    t = detected_t("--tag-size 0.08 --calib " + msg, kDir + "cli_pose.png", 3, &st, &out);
    ASSERT_EQ(st, 0) << out;
    ASSERT_EQ(t.size(), 3u) << out;
    EXPECT_LT(dist3(t, truth_t(truth_, 3)), 2e-3) << out;

    // a model zynqtag does not have is refused by name
    const std::string other = kDir + "cli_other_model.yaml";
    std::ofstream(other) << "image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n"
                            "  cols: 3\n  data: [520, 0, 318.5, 0, 515, 241.25, 0, 0, 1]\n"
                            "distortion_model: double_sphere\ndistortion_coefficients:\n"
                            "  rows: 1\n  cols: 6\n  data: [0, 0, 0, 0, 0, 0]\n";
    detected_t("--tag-size 0.08 --calib " + other, kDir + "cli_pose.png", 3, &st, &out);
    EXPECT_NE(st, 0) << out;
    EXPECT_NE(out.find("distortion_model 'double_sphere'"), std::string::npos) << out;
}

TEST_F(PoseCli, RosFisheyeCalibrationGivesTheRenderedPose) {
    // a wide-angle fisheye scene (the renderer projects through the same
    // equidistant model, checked against cv::fisheye in test_pose_unit)
    const std::string img = kDir + "cli_fisheye.png";
    int st = 0;
    std::string out = run(std::string(ZT_RENDER_BIN) + " -o " + img +
                              " --camera equidistant:300,300,319.5,239.5,-0.02,0.01,-0.004,0.001"
                              " --tag tag36h11,3,0.08,0.12,-0.06,0.35,15,-25,40",
                          &st);
    ASSERT_EQ(st, 0) << out;
    std::ifstream f(kDir + "cli_fisheye.json");
    std::stringstream ss;
    ss << f.rdbuf();
    const std::string truth = ss.str();
    auto ros = [&](const std::string& model) {
        const std::string p = kDir + "cli_fisheye_" + model + ".yaml";
        std::ofstream(p) << "image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n"
                            "  cols: 3\n  data: [300, 0, 319.5, 0, 300, 239.5, 0, 0, 1]\n"
                            "distortion_model: "
                         << model
                         << "\ndistortion_coefficients:\n  rows: 1\n  cols: 4\n"
                            "  data: [-0.02, 0.01, -0.004, 0.001]\n";
        return p;
    };
    auto t = detected_t("--tag-size 0.08 --calib " + ros("equidistant"), img, 3, &st, &out);
    ASSERT_EQ(st, 0) << out;
    ASSERT_EQ(t.size(), 3u) << out;
    EXPECT_LT(dist3(t, truth_t(truth, 3)), 3e-3) << out;
    // the same numbers read as plumb-bob miss by far more
    t = detected_t("--tag-size 0.08 --calib " + ros("plumb_bob"), img, 3, &st, &out);
    ASSERT_EQ(t.size(), 3u) << out;
    EXPECT_GT(dist3(t, truth_t(truth, 3)), 10e-3) << out;
}

TEST_F(PoseCli, AprilTagRosTagsYamlBundle) {
    const auto R = array_after(truth_, "\"R\":", truth_.find("\"pose\"", truth_.find("\"id\": 3")));
    ASSERT_EQ(R.size(), 9u);
    const double d[3] = {-0.10, 0.06, 0.05};
    double p[3];
    for (int c = 0; c < 3; ++c)
        p[c] = R[c] * d[0] + R[3 + c] * d[1] + R[6 + c] * d[2];
    // apriltag_ros's own layout (its example tags.yaml), flow style
    const std::string tags = kDir + "cli_tags.yaml";
    std::ofstream(tags) << "# apriltag_ros tags.yaml\nstandalone_tags:\n  [\n"
                           "    {id: 9, size: 0.05},\n  ]\ntag_bundles:\n  [\n    {\n"
                           "      name: 'pad',\n      layout:\n        [\n"
                           "          {id: 3, size: 0.08, x: 0.0, y: 0.0, z: 0.0, qw: 1.0, "
                           "qx: 0.0, qy: 0.0, qz: 0.0},\n"
                           "          {id: 4, size: 0.08, x: "
                        << p[0] << ", y: " << p[1] << ", z: " << p[2]
                        << ", qw: 1.0, qx: 0.0, qy: 0.0, qz: 0.0}\n        ]\n    }\n  ]\n";
    int st = 0;
    std::string out;
    const auto t = detected_t("--camera " + kCamera + " --bundle " + tags, kDir + "cli_pose.png",
                              -1, &st, &out);
    ASSERT_EQ(st, 0) << out;
    ASSERT_EQ(t.size(), 3u) << out;
    EXPECT_LT(dist3(t, truth_t(truth_, 3)), 2e-3) << out;
    const auto rec = nlohmann::json::parse(out.substr(0, out.find('\n')));
    EXPECT_EQ(rec["bundle"]["tags_used"], 2) << out;
    // FILE:NAME picks the bundle; another name is refused with the names there are
    detected_t("--camera " + kCamera + " --bundle " + tags + ":pad", kDir + "cli_pose.png", -1, &st,
               &out);
    EXPECT_EQ(st, 0) << out;
    detected_t("--camera " + kCamera + " --bundle " + tags + ":other", kDir + "cli_pose.png", -1,
               &st, &out);
    EXPECT_NE(st, 0) << out;
    EXPECT_NE(out.find("no bundle named 'other' (pad)"), std::string::npos) << out;
}
