// zynqtag-detect's pose options end to end: a scene from zynqtag-render, poses
// from --camera, --calib (a file cv::FileStorage wrote) and --bundle, checked
// against the renderer's ground truth; bad options fail with a message.
#include <gtest/gtest.h>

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
