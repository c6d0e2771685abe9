// zt::estimate_tag_pose and friends on exact and noisy synthetic corners:
// recovery, both planar minima, agreement with OpenCV, covariance against
// Monte Carlo, bad input, OpenCV calibration files, bundles, thesis frames.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>

#include "zynqtag/error.hpp"
#include "zynqtag/pose.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

zt::Mat3 rvec_to_R(double x, double y, double z) {
    cv::Mat R;
    cv::Rodrigues(cv::Vec3d(x, y, z), R);
    zt::Mat3 o;
    for (int k = 0; k < 9; ++k)
        o[static_cast<std::size_t>(k)] = R.at<double>(k / 3, k % 3);
    return o;
}

// Exact image of object point X under pose P (apriltag 3's pixel convention).
zt::Vec2 project(const zt::RigidPose& P, const zt::Vec3& X, const zt::CameraModel& cam) {
    double Xc[3];
    for (int r = 0; r < 3; ++r)
        Xc[r] = P.R[3 * r] * X[0] + P.R[3 * r + 1] * X[1] + P.R[3 * r + 2] * X[2] + P.t[r];
    double u, v;
    cam.project(Xc[0] / Xc[2], Xc[1] / Xc[2], u, v);
    return {u + zt::kApriltagPixelOffset, v + zt::kApriltagPixelOffset};
}

std::array<zt::Vec2, 4> tag_corners(const zt::RigidPose& P, double s, const zt::CameraModel& cam) {
    std::array<zt::Vec2, 4> c;
    const auto obj = zt::tag_object_corners(s);
    for (int k = 0; k < 4; ++k)
        c[static_cast<std::size_t>(k)] = project(P, obj[static_cast<std::size_t>(k)], cam);
    return c;
}

// The angle between two rotations from the Frobenius distance,
// ||A - B|| = 2 sqrt(2) sin(angle / 2), which stays exact near zero (acos does not).
double rot_diff_deg(const zt::Mat3& A, const zt::Mat3& B) {
    double f = 0;
    for (int k = 0; k < 9; ++k)
        f += std::pow(A[static_cast<std::size_t>(k)] - B[static_cast<std::size_t>(k)], 2);
    return 2 * std::asin(std::min(1.0, std::sqrt(f) / (2 * std::sqrt(2.0)))) * 180 / kPi;
}

double t_diff(const zt::Vec3& a, const zt::Vec3& b) {
    return std::sqrt(std::pow(a[0] - b[0], 2) + std::pow(a[1] - b[1], 2) +
                     std::pow(a[2] - b[2], 2));
}

zt::CameraModel test_camera(bool distorted) {
    zt::CameraModel c = zt::CameraModel::parse(
        distorted ? "610,605,322.5,238.7,-0.27,0.08,0.0012,-0.0009,-0.01" : "610,605,322.5,238.7");
    c.width = 640;
    c.height = 480;
    return c;
}

zt::RigidPose random_pose(std::mt19937& rng) {
    std::uniform_real_distribution<double> a(-0.9, 0.9), xy(-0.08, 0.08), z(0.25, 1.5);
    zt::RigidPose P;
    P.R = rvec_to_R(a(rng), a(rng), 3 * a(rng));
    P.t = {xy(rng), xy(rng), z(rng)};
    return P;
}

TEST(Pose, RecoversExactPoseWithAndWithoutDistortion) {
    std::mt19937 rng(5);
    for (bool dist : {false, true}) {
        const auto cam = test_camera(dist);
        int n = 0;
        for (int i = 0; i < 200; ++i) {
            const auto P = random_pose(rng);
            // Keep poses whose tag faces the camera and is fully in view.
            if (P.R[8] < 0.2)
                continue;
            const auto c = tag_corners(P, 0.1, cam);
            bool in = true;
            for (const auto& p : c)
                in = in && p[0] > 1 && p[1] > 1 && p[0] < 639 && p[1] < 479;
            if (!in)
                continue;
            const auto r = zt::estimate_tag_pose(c, 0.1, cam);
            ASSERT_TRUE(r.best.valid);
            EXPECT_LT(rot_diff_deg(r.best.pose.R, P.R), 1e-6);
            EXPECT_LT(t_diff(r.best.pose.t, P.t), 1e-9);
            EXPECT_LT(r.best.error, 1e-6);
            ++n;
        }
        EXPECT_GT(n, 50);
    }
}

TEST(Pose, BothPlanarMinimaAreReported) {
    // A small, far, tilted tag: the classic two-fold ambiguity.
    const auto cam = test_camera(false);
    zt::RigidPose P;
    P.R = rvec_to_R(0.5, 0.2, 0.3);
    P.t = {0.05, -0.03, 2.0};
    auto c = tag_corners(P, 0.1, cam);
    const auto r = zt::estimate_tag_pose(c, 0.1, cam);
    ASSERT_TRUE(r.alt.valid);
    EXPECT_GE(r.alt.error, r.best.error);
    EXPECT_GT(rot_diff_deg(r.alt.pose.R, r.best.pose.R), 5.0);
    EXPECT_LT(rot_diff_deg(r.best.pose.R, P.R), 1e-6);
    // With noise both fit within a fraction of a pixel: the ratio says so.
    std::mt19937 rng(9);
    std::normal_distribution<double> nd(0, 0.3);
    for (auto& p : c) {
        p[0] += nd(rng);
        p[1] += nd(rng);
    }
    const auto rn = zt::estimate_tag_pose(c, 0.1, cam);
    ASSERT_TRUE(rn.alt.valid);
    EXPECT_LT(rn.alt.error, 1.0);
    EXPECT_GE(rn.ambiguity_ratio(), 1.0);
}

TEST(Pose, ReprojectionErrorNoWorseThanOpenCVIppeSquare) {
    std::mt19937 rng(11);
    std::normal_distribution<double> nd(0, 0.5);
    const auto cam = test_camera(true);
    const cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
    const cv::Mat D =
        (cv::Mat_<double>(1, 5) << cam.dist.k1, cam.dist.k2, cam.dist.p1, cam.dist.p2, cam.dist.k3);
    int n = 0;
    for (int i = 0; i < 300 && n < 60; ++i) {
        const auto P = random_pose(rng);
        if (P.R[8] < 0.3)
            continue;
        auto c = tag_corners(P, 0.1, cam);
        bool in = true;
        for (auto& p : c) {
            p[0] += nd(rng);
            p[1] += nd(rng);
            in = in && p[0] > 1 && p[1] > 1 && p[0] < 639 && p[1] < 479;
        }
        if (!in)
            continue;
        ++n;
        const auto r = zt::estimate_tag_pose(c, 0.1, cam);
        std::vector<cv::Point3d> obj;
        for (const auto& o : zt::tag_object_corners(0.1))
            obj.emplace_back(o[0], o[1], o[2]);
        std::vector<cv::Point2d> img;
        for (const auto& p : c)
            img.emplace_back(p[0] - 0.5, p[1] - 0.5);
        cv::Mat rvec, tvec;
        ASSERT_TRUE(cv::solvePnP(obj, img, K, D, rvec, tvec, false, cv::SOLVEPNP_IPPE_SQUARE));
        std::vector<cv::Point2d> re;
        cv::projectPoints(obj, rvec, tvec, K, D, re);
        double e = 0;
        for (int k = 0; k < 4; ++k)
            e +=
                std::pow(re[static_cast<std::size_t>(k)].x - img[static_cast<std::size_t>(k)].x,
                         2) +
                std::pow(re[static_cast<std::size_t>(k)].y - img[static_cast<std::size_t>(k)].y, 2);
        EXPECT_LE(r.best.error, std::sqrt(e / 4) + 1e-9);
    }
    EXPECT_EQ(n, 60);
}

TEST(Pose, CovarianceMatchesMonteCarlo) {
    const auto cam = test_camera(false);
    zt::RigidPose P;
    P.R = rvec_to_R(0.3, -0.2, 0.4);
    P.t = {0.02, 0.01, 0.8};
    const auto c0 = tag_corners(P, 0.1, cam);
    zt::PoseOptions opt;
    opt.corner_sigma_px = 0.2;
    const auto r0 = zt::estimate_tag_pose(c0, 0.1, cam, opt);
    std::mt19937 rng(3);
    std::normal_distribution<double> nd(0, 0.2);
    const int N = 400;
    double s[3] = {0, 0, 0};
    for (int i = 0; i < N; ++i) {
        auto c = c0;
        for (auto& p : c) {
            p[0] += nd(rng);
            p[1] += nd(rng);
        }
        const auto r = zt::estimate_tag_pose(c, 0.1, cam, opt);
        for (int k = 0; k < 3; ++k)
            s[k] += std::pow(
                r.best.pose.t[static_cast<std::size_t>(k)] - P.t[static_cast<std::size_t>(k)], 2);
    }
    for (int k = 0; k < 3; ++k) {
        const double mc = std::sqrt(s[k] / N);
        const double pred = std::sqrt(r0.covariance[static_cast<std::size_t>(7 * (k + 3))]);
        std::printf("t[%d]: Monte Carlo sigma %.3g m, predicted %.3g m\n", k, mc, pred);
        EXPECT_NEAR(pred, mc, 0.25 * mc);
    }
}

TEST(Pose, BadInputIsAClearError) {
    const auto cam = test_camera(false);
    const std::array<zt::Vec2, 4> good = {{{300, 300}, {400, 300}, {400, 200}, {300, 200}}};
    EXPECT_NO_THROW(zt::estimate_tag_pose(good, 0.1, cam));
    EXPECT_THROW(zt::estimate_tag_pose(good, 0, cam), zt::InvalidArgument);
    EXPECT_THROW(zt::estimate_tag_pose(good, -0.1, cam), zt::InvalidArgument);
    EXPECT_THROW(zt::estimate_tag_pose(good, std::nan(""), cam), zt::InvalidArgument);
    const std::array<zt::Vec2, 4> collinear = {{{300, 300}, {350, 300}, {400, 300}, {450, 300}}};
    EXPECT_THROW(zt::estimate_tag_pose(collinear, 0.1, cam), zt::InvalidArgument);
    const std::array<zt::Vec2, 4> three = {{{300, 300}, {400, 300}, {500, 300}, {300, 200}}};
    EXPECT_THROW(zt::estimate_tag_pose(three, 0.1, cam), zt::InvalidArgument);
    const std::array<zt::Vec2, 4> tiny = {{{300, 300}, {301, 300}, {301, 299}, {300, 299}}};
    EXPECT_THROW(zt::estimate_tag_pose(tiny, 0.1, cam), zt::InvalidArgument);
    const std::array<zt::Vec2, 4> bowtie = {{{300, 300}, {400, 200}, {400, 300}, {300, 200}}};
    EXPECT_THROW(zt::estimate_tag_pose(bowtie, 0.1, cam), zt::InvalidArgument);
    const std::array<zt::Vec2, 4> outside = {{{600, 300}, {700, 300}, {700, 200}, {600, 200}}};
    EXPECT_THROW(zt::estimate_tag_pose(outside, 0.1, cam), zt::InvalidArgument);
    auto nan = good;
    nan[2][1] = std::nan("");
    EXPECT_THROW(zt::estimate_tag_pose(nan, 0.1, cam), zt::InvalidArgument);
    zt::CameraModel bad = cam;
    bad.fx = 0;
    EXPECT_THROW(zt::estimate_tag_pose(good, 0.1, bad), zt::InvalidArgument);
    try {
        zt::estimate_tag_pose(collinear, 0.1, cam);
    } catch (const zt::InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("collinear"), std::string::npos) << e.what();
    }
}

// ---- OpenCV calibration files ----------------------------------------------

std::string write_temp(const std::string& name, const std::string& text) {
    const std::string path = ::testing::TempDir() + name;
    std::ofstream(path) << text;
    return path;
}

TEST(Calibration, ReadsWhatCvFileStorageWrites) {
    const cv::Mat K = (cv::Mat_<double>(3, 3) << 612.25, 0, 318.125, 0, 611.5, 242.75, 0, 0, 1);
    const cv::Mat D = (cv::Mat_<double>(1, 5) << -0.281, 0.0912, 0.00123, -0.00045, -0.0107);
    for (const char* ext : {".yaml", ".xml", ".yml"}) {
        const std::string path = ::testing::TempDir() + "calib" + ext;
        {
            cv::FileStorage fs(path, cv::FileStorage::WRITE);
            fs << "image_width" << 640 << "image_height" << 480;
            fs << "camera_matrix" << K << "distortion_coefficients" << D;
            fs << "avg_reprojection_error" << 0.21;
        }
        const zt::CameraModel c = zt::read_opencv_calibration(path);
        EXPECT_DOUBLE_EQ(c.fx, 612.25) << ext;
        EXPECT_DOUBLE_EQ(c.fy, 611.5);
        EXPECT_DOUBLE_EQ(c.cx, 318.125);
        EXPECT_DOUBLE_EQ(c.cy, 242.75);
        EXPECT_DOUBLE_EQ(c.dist.k1, -0.281);
        EXPECT_DOUBLE_EQ(c.dist.k2, 0.0912);
        EXPECT_DOUBLE_EQ(c.dist.p1, 0.00123);
        EXPECT_DOUBLE_EQ(c.dist.p2, -0.00045);
        EXPECT_DOUBLE_EQ(c.dist.k3, -0.0107);
        EXPECT_EQ(c.width, 640);
        EXPECT_EQ(c.height, 480);
    }
    // Eight coefficients with the rational terms zero, as calibrateCamera can write.
    const cv::Mat D8 = (cv::Mat_<double>(8, 1) << -0.2, 0.05, 0, 0, 0, 0, 0, 0);
    const std::string p8 = ::testing::TempDir() + "calib8.yaml";
    {
        cv::FileStorage fs(p8, cv::FileStorage::WRITE);
        fs << "camera_matrix" << K << "distortion_coefficients" << D8;
    }
    EXPECT_DOUBLE_EQ(zt::read_opencv_calibration(p8).dist.k1, -0.2);
}

TEST(Calibration, ReadsRosStyleYaml) {
    const std::string p = write_temp(
        "ros.yaml",
        "image_width: 752\nimage_height: 480\ncamera_name: cam0\n"
        "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [458.654, 0, 367.215, 0, "
        "457.296, 248.375,\n    0, 0, 1]\n"
        "distortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n"
        "  cols: 5\n  data: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, 0.0]\n");
    const auto c = zt::read_opencv_calibration(p);
    EXPECT_DOUBLE_EQ(c.fx, 458.654);
    EXPECT_DOUBLE_EQ(c.cy, 248.375);
    EXPECT_DOUBLE_EQ(c.dist.p2, 1.76187114e-05);
    EXPECT_EQ(c.width, 752);
}

TEST(Calibration, NonsenseIsAClearError) {
    EXPECT_THROW(zt::read_opencv_calibration("/nonexistent/calib.yaml"), zt::IoError);
    const char* bad[] = {
        "hello world\n",
        "%YAML:1.0\n---\nimage_width: 640\n",
        "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n   rows: 2\n   cols: 3\n   dt: d\n   data: "
        "[1,2,3,4,5,6]\n",
        "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ "
        "-5, 0, 3, 0, 5, 2, 0, 0, 1 ]\n",
        "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ "
        "5, 0, 3, 0, 5, 2, 0, 0, 1 ]\n"
        "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 8\n   dt: d\n   data: "
        "[0.1,0,0,0,0,0.5,0,0]\n",
        "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ "
        "5, 0, 3, 0, 5, 2, 0, 0, 1 \n",
        "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ "
        "5, 0, 3, 0, five, 2, 0, 0, 1 ]\n",
        "<?xml version=\"1.0\"?>\n<opencv_storage>\n<camera_matrix "
        "type_id=\"opencv-matrix\"><rows>3</rows>"
        "<cols>3</cols><dt>d</dt><data>1 0 0 0 1 0 0 0</data></camera_matrix></opencv_storage>\n",
        "<?xml version=\"1.0\"?>\n<opencv_storage>\n<camera_matrix "
        "type_id=\"opencv-matrix\"><rows>3</rows>\n",
    };
    int i = 0;
    for (const char* text : bad) {
        const std::string p = write_temp("bad" + std::to_string(i++) + ".yaml", text);
        EXPECT_THROW(zt::read_opencv_calibration(p), zt::InvalidArgument) << text;
    }
}

// ---- Bundles ----------------------------------------------------------------

TEST(Bundle, PlanarAndNonPlanarBundlesRecoverThePose) {
    const auto cam = test_camera(true);
    // A landing pad: four tags on one plane, and a cube corner (three faces).
    const zt::Bundle pad = zt::parse_bundle(
        "# landing pad\ntag36h11 0 0.08 -0.06 -0.06 0\ntag36h11 1 0.08 0.06 -0.06 0\n"
        "tag36h11 2 0.08 -0.06 0.06 0\ntag36h11 3 0.04 0.06 0.06 0 0 0 90\n",
        "pad");
    const zt::Bundle cube = zt::parse_bundle(
        "tag36h11 10 0.08 0 0 -0.05\ntag36h11 11 0.08 0.05 0 0 0 -90 0\n"
        "tag36h11 12 0.08 0 0.05 0 90 0 0\n",
        "cube");
    ASSERT_EQ(pad.tags.size(), 4u);
    for (const zt::Bundle* b : {&pad, &cube}) {
        zt::RigidPose P;
        P.R = rvec_to_R(0.35, -0.5, 0.2);
        P.t = {0.01, 0.02, 0.6};
        std::vector<zt::BundleObservation> seen;
        for (const auto& t : b->tags) {
            // Tag pose in the camera: P * (tag in bundle).
            zt::RigidPose T;
            for (int r = 0; r < 3; ++r) {
                for (int c = 0; c < 3; ++c) {
                    double v = 0;
                    for (int k = 0; k < 3; ++k)
                        v += P.R[static_cast<std::size_t>(3 * r + k)] *
                             t.pose.R[static_cast<std::size_t>(3 * k + c)];
                    T.R[static_cast<std::size_t>(3 * r + c)] = v;
                }
                double v = P.t[static_cast<std::size_t>(r)];
                for (int k = 0; k < 3; ++k)
                    v += P.R[static_cast<std::size_t>(3 * r + k)] *
                         t.pose.t[static_cast<std::size_t>(k)];
                T.t[static_cast<std::size_t>(r)] = v;
            }
            zt::BundleObservation o;
            o.family = t.family;
            o.id = t.id;
            o.corners = tag_corners(T, t.size, cam);
            seen.push_back(o);
        }
        seen.push_back({"tag36h11", 99, {{{10, 10}, {20, 10}, {20, 20}, {10, 20}}}});  // not in it
        int used = 0;
        const auto r = zt::estimate_bundle_pose(*b, seen, cam, {}, &used);
        EXPECT_EQ(used, static_cast<int>(b->tags.size()));
        EXPECT_LT(rot_diff_deg(r.best.pose.R, P.R), 1e-6);
        EXPECT_LT(t_diff(r.best.pose.t, P.t), 1e-9);
        EXPECT_LT(r.best.error, 1e-6);
    }
    EXPECT_THROW(zt::estimate_bundle_pose(pad, {{"tag36h11", 7, {}}}, cam), zt::InvalidArgument);
    EXPECT_THROW(zt::parse_bundle("tag36h11 0 0.1 0 0\n", "x"), zt::InvalidArgument);
    EXPECT_THROW(zt::parse_bundle("tag36h11 0 -0.1 0 0 0\n", "x"), zt::InvalidArgument);
    EXPECT_THROW(zt::parse_bundle("tag36h11 0 0.1 0 0 0\ntag36h11 0 0.1 1 0 0\n", "x"),
                 zt::InvalidArgument);
    EXPECT_THROW(zt::parse_bundle("# nothing\n", "x"), zt::InvalidArgument);
    EXPECT_THROW(zt::read_bundle("/nonexistent/bundle.txt"), zt::IoError);
}

// ---- Thesis frames -------------------------------------------------------------

TEST(ThesisFrames, UnityAnglesComeBackWithTheThesisSigns) {
    for (const auto& a : std::vector<std::array<double, 3>>{
             {10, -30, 8}, {-12, 0, -15}, {15, 35, 0}, {0, 55, 16}}) {
        const zt::RigidPose P = zt::tag_pose_from_unity(0, 0, -50, a[0], a[2], a[1], 0.0114);
        const zt::CameraInTag c = zt::camera_in_tag(P);
        EXPECT_NEAR(c.pitch_deg, a[0], 1e-9);
        EXPECT_NEAR(c.roll_deg, -a[1], 1e-9);
        EXPECT_NEAR(c.yaw_deg, -a[2], 1e-9);
        EXPECT_NEAR(c.pose.t[2], -50 * 0.0114, 1e-12);  // the camera sits at Unity z = -50
    }
    // Camera moved right (Unity +x): the tag is to its left, thesis y > 0;
    // camera moved up: the tag is below, thesis z < 0.
    const auto right = zt::camera_in_tag(zt::tag_pose_from_unity(5, 0, -22, 0, 0, 0, 0.0114));
    EXPECT_NEAR(right.thesis_xyz[0], 22 * 0.0114, 1e-12);
    EXPECT_NEAR(right.thesis_xyz[1], 5 * 0.0114, 1e-12);
    const auto up = zt::camera_in_tag(zt::tag_pose_from_unity(0, 3, -22, 0, 0, 0, 0.0114));
    EXPECT_NEAR(up.thesis_xyz[2], -3 * 0.0114, 1e-12);
    // Looking up (Unity pitch < 0): the tag appears below the image centre.
    const auto P = zt::tag_pose_from_unity(0, 0, -30, -10, 0, 0, 0.0114);
    EXPECT_GT(P.t[1], 0);
}

}  // namespace

// The equidistant model against OpenCV's own (cv::fisheye::distortPoints),
// its Jacobian against finite differences, unproject() as its inverse, and a
// pose through it.
TEST(Fisheye, MatchesOpenCVFisheyeAndInverts) {
    zt::CameraModel cam;
    cam.fx = 300;
    cam.fy = 298;
    cam.cx = 319.5;
    cam.cy = 239.5;
    cam.dist.model = zt::Distortion::Model::Equidistant;
    cam.dist.k1 = -0.02;
    cam.dist.k2 = 0.01;
    cam.dist.k3 = -0.004;
    cam.dist.k4 = 0.001;
    const cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
    const cv::Mat D =
        (cv::Mat_<double>(1, 4) << cam.dist.k1, cam.dist.k2, cam.dist.k3, cam.dist.k4);
    for (double x = -1.5; x <= 1.5; x += 0.25)
        for (double y = -1.2; y <= 1.2; y += 0.3) {
            std::vector<cv::Point2d> in{{x, y}}, out;
            cv::fisheye::distortPoints(in, out, K, D);
            double u, v;
            cam.project(x, y, u, v);
            EXPECT_NEAR(u, out[0].x, 1e-9) << x << "," << y;
            EXPECT_NEAR(v, out[0].y, 1e-9) << x << "," << y;
            double J[4], a, b, c, d;
            cam.distort_jacobian(x, y, J);
            const double h = 1e-6;
            cam.distort(x + h, y, a, b);
            cam.distort(x - h, y, c, d);
            EXPECT_NEAR(J[0], (a - c) / (2 * h), 1e-6);
            EXPECT_NEAR(J[2], (b - d) / (2 * h), 1e-6);
            cam.distort(x, y + h, a, b);
            cam.distort(x, y - h, c, d);
            EXPECT_NEAR(J[1], (a - c) / (2 * h), 1e-6);
            EXPECT_NEAR(J[3], (b - d) / (2 * h), 1e-6);
            double xb, yb;
            ASSERT_TRUE(cam.unproject(u, v, xb, yb)) << x << "," << y;
            EXPECT_NEAR(xb, x, 1e-9);
            EXPECT_NEAR(yb, y, 1e-9);
        }
    // the centre: no division by zero
    double J[4];
    cam.distort_jacobian(0, 0, J);
    EXPECT_NEAR(J[0], 1, 1e-12);
    EXPECT_NEAR(J[1], 0, 1e-12);

    // a pose through the fisheye from corners OpenCV projected
    const double s = 0.1;
    const std::vector<cv::Point3d> obj = {
        {-s / 2, s / 2, 0}, {s / 2, s / 2, 0}, {s / 2, -s / 2, 0}, {-s / 2, -s / 2, 0}};
    const cv::Vec3d rvec(0.3, -0.5, 0.2), tvec(0.25, -0.1, 0.4);
    std::vector<cv::Point2d> img;
    cv::fisheye::projectPoints(obj, img, rvec, tvec, K, D);
    std::array<zt::Vec2, 4> corners;
    for (int k = 0; k < 4; ++k)  // to apriltag's pixel convention
        corners[static_cast<std::size_t>(k)] = {img[static_cast<std::size_t>(k)].x + 0.5,
                                                img[static_cast<std::size_t>(k)].y + 0.5};
    const zt::PoseResult p = zt::estimate_tag_pose(corners, s, cam);
    EXPECT_NEAR(p.best.pose.t[0], tvec[0], 1e-6);
    EXPECT_NEAR(p.best.pose.t[1], tvec[1], 1e-6);
    EXPECT_NEAR(p.best.pose.t[2], tvec[2], 1e-6);
}

TEST(Calibration, RosFisheyeAndUnknownModels) {
    const std::string head =
        "image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
        "  data: [300, 0, 319.5, 0, 300, 239.5, 0, 0, 1]\n";
    const auto cam = zt::parse_opencv_calibration(
        head +
            "distortion_model: equidistant\ndistortion_coefficients:\n  rows: 1\n  cols: 4\n"
            "  data: [-0.02, 0.01, -0.004, 0.001]\n",
        "fish.yaml");
    EXPECT_EQ(cam.dist.model, zt::Distortion::Model::Equidistant);
    EXPECT_EQ(cam.dist.k4, 0.001);
    EXPECT_EQ(cam.dist.p1, 0);
    EXPECT_THROW(zt::parse_opencv_calibration(
                     head + "distortion_model: equidistant\ndistortion_coefficients:\n  rows: 1\n"
                            "  cols: 5\n  data: [0, 0, 0, 0, 0]\n",
                     "fish5.yaml"),
                 zt::InvalidArgument);
    try {
        zt::parse_opencv_calibration(head + "distortion_model: 'kannala_brandt8'\n", "kb.yaml");
        FAIL() << "an unknown model was accepted";
    } catch (const zt::InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("kannala_brandt8"), std::string::npos) << e.what();
    }
}
