// Pose estimation in steady state makes no heap allocation: every malloc of
// the process is counted (tests/common/count_malloc.hpp) around single-tag
// poses, general point sets, bundles (planar and not, a family name too long
// for std::string's inline buffer) and the C API's detect + pose calls, after
// one warm-up call of each kind on the thread. The failures a flight meets
// every frame (no tag of the bundle in view, a tag too small for a pose)
// allocate nothing either.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include <zynqtag/zynqtag.h>
#include <zynqtag/error.hpp>
#include <zynqtag/pose.hpp>

#include "../detect/scene.hpp"
// after every system header (it defines malloc and friends)
#include "../common/count_malloc.hpp"

namespace {

zt::Mat3 rotation(double x, double y, double z) {  // Rodrigues
    const double th = std::sqrt(x * x + y * y + z * z);
    zt::Mat3 R{1, 0, 0, 0, 1, 0, 0, 0, 1};
    if (th < 1e-12)
        return R;
    const double k[3] = {x / th, y / th, z / th}, c = std::cos(th), s = std::sin(th);
    for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) {
            const double skew = r == q ? 0 : (r + 1) % 3 == q ? -k[3 - r - q] : k[3 - r - q];
            R[static_cast<std::size_t>(3 * r + q)] =
                (r == q ? c : 0) + (1 - c) * k[r] * k[q] + s * skew;
        }
    return R;
}

zt::RigidPose pose(double rx, double ry, double rz, double tx, double ty, double tz) {
    zt::RigidPose P;
    P.R = rotation(rx, ry, rz);
    P.t = {tx, ty, tz};
    return P;
}

zt::RigidPose compose(const zt::RigidPose& A, const zt::RigidPose& B) {  // A * B
    zt::RigidPose C;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            double v = 0;
            for (int k = 0; k < 3; ++k)
                v += A.R[static_cast<std::size_t>(3 * r + k)] *
                     B.R[static_cast<std::size_t>(3 * k + c)];
            C.R[static_cast<std::size_t>(3 * r + c)] = v;
        }
        double v = A.t[static_cast<std::size_t>(r)];
        for (int k = 0; k < 3; ++k)
            v += A.R[static_cast<std::size_t>(3 * r + k)] * B.t[static_cast<std::size_t>(k)];
        C.t[static_cast<std::size_t>(r)] = v;
    }
    return C;
}

zt::Vec2 project(const zt::RigidPose& P, const zt::Vec3& X, const zt::CameraModel& cam) {
    double Xc[3];
    for (std::size_t r = 0; r < 3; ++r)
        Xc[r] = P.R[3 * r] * X[0] + P.R[3 * r + 1] * X[1] + P.R[3 * r + 2] * X[2] + P.t[r];
    double u, v;
    cam.project(Xc[0] / Xc[2], Xc[1] / Xc[2], u, v);
    return {u + zt::kApriltagPixelOffset, v + zt::kApriltagPixelOffset};
}

std::array<zt::Vec2, 4> tag_corners(const zt::RigidPose& P, double s, const zt::CameraModel& cam) {
    std::array<zt::Vec2, 4> c;
    const auto obj = zt::tag_object_corners(s);
    for (std::size_t k = 0; k < 4; ++k)
        c[k] = project(P, obj[k], cam);
    return c;
}

zt::CameraModel camera(bool distorted) {
    zt::CameraModel c = zt::CameraModel::parse(
        distorted ? "610,605,322.5,238.7,-0.27,0.08,0.0012,-0.0009,-0.01" : "600,600,319.5,239.5");
    c.width = 640;
    c.height = 480;
    return c;
}

// Observations of every tag of the bundle seen from P, plus one tag not in it.
std::vector<zt::BundleObservation> observe(const zt::Bundle& b, const zt::RigidPose& P,
                                           const zt::CameraModel& cam) {
    std::vector<zt::BundleObservation> seen;
    for (const auto& t : b.tags)
        seen.push_back({t.family, t.id, tag_corners(compose(P, t.pose), t.size, cam)});
    seen.push_back({"tag36h11", 99, {{{10, 10}, {40, 10}, {40, 40}, {10, 40}}}});
    return seen;
}

// A landing pad on one plane, two families (tagStandard41h12: a name longer
// than std::string's inline buffer).
const char* const kPad =
    "tag36h11 0 0.08 -0.06 -0.06 0\n"
    "tag36h11 1 0.08 0.06 -0.06 0\n"
    "tagStandard41h12 2 0.08 -0.06 0.06 0\n"
    "tagStandard41h12 3 0.04 0.06 0.06 0 0 0 90\n";
// A cube corner: three faces, not planar.
const char* const kCube =
    "tag36h11 10 0.08 0 0 -0.05\n"
    "tagStandard41h12 11 0.08 0.05 0 0 0 -90 0\n"
    "tag36h11 12 0.08 0 0.05 0 90 0 0\n";

}  // namespace

TEST(PoseAlloc, CounterSeesAllocations) {
    const long n = allocations_during([] {
        std::vector<zt::Vec3> v(7);
        volatile double sink = v[3][1];
        (void)sink;
    });
    EXPECT_GE(n, 1);
}

TEST(PoseAlloc, TagPose) {
    for (bool distorted : {false, true}) {
        const auto cam = camera(distorted);
        std::vector<std::array<zt::Vec2, 4>> corners;
        for (int i = 0; i < 24; ++i)
            corners.push_back(tag_corners(pose(0.05 * i - 0.6, 0.4 - 0.03 * i, 0.3 * i,
                                               0.004 * i - 0.05, 0.03 - 0.002 * i, 0.3 + 0.05 * i),
                                          0.1, cam));
        zt::estimate_tag_pose(corners[0], 0.1, cam);  // warm-up
        int ok = 0, alt = 0;
        const long n = allocations_during([&] {
            for (const auto& c : corners) {
                const zt::PoseResult r = zt::estimate_tag_pose(c, 0.1, cam);
                ok += r.best.valid && r.best.error < 1e-6;
                alt += r.alt.valid;
            }
        });
        EXPECT_EQ(n, 0) << (distorted ? "distorted" : "pinhole") << ": " << n << " allocations in "
                        << corners.size() << " tag poses";
        EXPECT_EQ(ok, 24);
        EXPECT_GT(alt, 0);  // both minima refined on some
        std::printf("tag pose (%s): %.2f allocations per pose\n",
                    distorted ? "distorted" : "pinhole", static_cast<double>(n) / 24);
    }
}

TEST(PoseAlloc, GeneralPointSets) {
    const auto cam = camera(true);
    const zt::RigidPose P = pose(0.3, -0.2, 0.5, 0.02, -0.01, 0.7);
    // Eight points on a plane; and two tags' corners on two planes.
    std::vector<zt::Vec3> planar, cube;
    for (int i = 0; i < 8; ++i)
        planar.push_back({0.05 * std::cos(i * 0.8), 0.04 * std::sin(i * 0.8) + 0.01 * i, 0});
    for (const auto& X : zt::tag_object_corners(0.08))
        cube.push_back({X[0], X[1], -0.05});
    for (const auto& X : zt::tag_object_corners(0.08))
        cube.push_back({0.05, X[1], X[0]});
    const std::vector<std::vector<int>> groups = {{0, 1, 2, 3}, {4, 5, 6, 7}};
    std::vector<zt::Vec2> planar_img, cube_img;
    for (const auto& X : planar)
        planar_img.push_back(project(P, X, cam));
    for (const auto& X : cube)
        cube_img.push_back(project(P, X, cam));
    zt::estimate_pose(planar, planar_img, cam);  // warm-up
    zt::estimate_pose(cube, cube_img, cam, {}, groups);
    double worst = 0;
    const long n = allocations_during([&] {
        for (int rep = 0; rep < 8; ++rep) {
            worst = std::max(worst, zt::estimate_pose(planar, planar_img, cam).best.error);
            worst = std::max(worst, zt::estimate_pose(cube, cube_img, cam, {}, groups).best.error);
            worst = std::max(worst, zt::reprojection_rms(P, cube, cube_img, cam));
        }
    });
    EXPECT_EQ(n, 0) << n << " allocations in 16 poses and 8 reprojections";
    EXPECT_LT(worst, 1e-6);
    std::printf("general point sets: %.2f allocations per pose\n", static_cast<double>(n) / 16);
}

TEST(PoseAlloc, BundlePose) {
    const auto cam = camera(true);
    for (const char* text : {kPad, kCube}) {
        const zt::Bundle b = zt::parse_bundle(text, "bundle");
        std::vector<std::vector<zt::BundleObservation>> frames;
        for (int i = 0; i < 6; ++i) {
            auto seen = observe(
                b, pose(0.35 - 0.05 * i, -0.5 + 0.1 * i, 0.2 * i, 0.01, 0.02, 0.5 + 0.04 * i), cam);
            if (i % 3 == 2)
                seen.erase(seen.begin());  // one tag out of view
            frames.push_back(seen);
        }
        int used = 0;
        zt::estimate_bundle_pose(b, frames[0], cam, {}, &used);  // warm-up
        double worst = 0;
        const long n = allocations_during([&] {
            for (const auto& seen : frames)
                worst =
                    std::max(worst, zt::estimate_bundle_pose(b, seen, cam, {}, &used).best.error);
        });
        EXPECT_EQ(n, 0) << n << " allocations in " << frames.size() << " bundle poses";
        EXPECT_LT(worst, 1e-6);
        std::printf("bundle pose (%s): %.2f allocations per pose\n",
                    text == kPad ? "planar pad" : "cube", static_cast<double>(n) / 6);
    }
}

// The non-throwing calls: a failure every frame allocates nothing, and its
// reason is the message the throwing call carries.
TEST(PoseAlloc, TryCallsFailWithoutAllocating) {
    const auto cam = camera(true);
    const zt::Bundle pad = zt::parse_bundle(kPad, "pad");
    const std::array<zt::Vec2, 4> tiny = {{{100, 100}, {101, 100}, {101, 101}, {100, 101}}};
    const std::array<zt::Vec2, 4> flat = {{{100, 100}, {200, 100}, {300, 100}, {150, 200}}};
    const std::array<zt::Vec2, 4> good = tag_corners(pose(0.2, 0.1, 0.3, 0, 0, 0.5), 0.1, cam);
    // tags not in the pad, kept in place as a frame loop keeps them
    std::vector<zt::BundleObservation> others = {{"tagStandard41h12", 40, good},
                                                 {"tag36h11", 41, good}};
    auto expect_message = [](auto f, const char* why) {
        try {
            f();
            ADD_FAILURE() << "no exception for " << why;
        } catch (const zt::InvalidArgument& e) {
            EXPECT_STREQ(e.what(), why);
        }
    };
    zt::PoseResult r;
    const char* why = nullptr;
    int used = -1;
    ASSERT_FALSE(zt::try_estimate_tag_pose(tiny, 0.1, cam, {}, r, &why));
    expect_message([&] { zt::estimate_tag_pose(tiny, 0.1, cam); }, why);
    ASSERT_FALSE(zt::try_estimate_tag_pose(flat, 0.1, cam, {}, r, &why));
    expect_message([&] { zt::estimate_tag_pose(flat, 0.1, cam); }, why);
    ASSERT_FALSE(
        zt::try_estimate_bundle_pose(pad, others.data(), others.size(), cam, {}, r, &used, &why));
    EXPECT_EQ(used, 0);
    expect_message([&] { zt::estimate_bundle_pose(pad, others, cam); }, why);
    ASSERT_TRUE(zt::try_estimate_tag_pose(good, 0.1, cam, {}, r, &why));
    const zt::PoseResult thrown = zt::estimate_tag_pose(good, 0.1, cam);
    EXPECT_EQ(r.best.pose.R, thrown.best.pose.R);
    EXPECT_EQ(r.best.pose.t, thrown.best.pose.t);
    EXPECT_EQ(r.covariance, thrown.covariance);

    int failed = 0;
    const long n = allocations_during([&] {
        for (int rep = 0; rep < 8; ++rep) {
            failed += !zt::try_estimate_tag_pose(tiny, 0.1, cam, {}, r, &why);
            failed += !zt::try_estimate_tag_pose(flat, 0.1, cam, {}, r);
            failed += !zt::try_estimate_bundle_pose(pad, others.data(), rep % 3, cam, {}, r, &used);
            failed += !zt::try_estimate_tag_pose(good, 0.1, cam, {}, r);
        }
    });
    EXPECT_EQ(n, 0) << n << " allocations in 32 calls, 24 of them failing";
    EXPECT_EQ(failed, 24);
}

TEST(PoseAlloc, CApiDetectAndPose) {
    const auto cam = camera(false);
    const zt::Bundle pad = zt::parse_bundle(kPad, "pad");
    std::vector<cv::Mat> scenes;
    for (int i = 0; i < 3; ++i) {
        const zt::RigidPose P = pose(0.2 * i - 0.2, 0.15 - 0.1 * i, 0.4 * i, 0.01 * i, -0.01, 0.45);
        std::vector<zt_test::TagPlacement> tags;
        for (const auto& t : pad.tags) {
            zt_test::TagPlacement pl;
            pl.family = t.family;
            pl.id = t.id;
            pl.corners = tag_corners(compose(P, t.pose), t.size, cam);
            tags.push_back(pl);
        }
        zt_test::SceneOptions o;
        o.seed = static_cast<unsigned>(i + 1);
        o.supersample = 4;
        scenes.push_back(zt_test::render(tags, o));
    }
    zt_detector_config dc;
    zt_detector_config_init(&dc);
    dc.families = "tag36h11,tagStandard41h12";
    zt_detector* det = nullptr;
    ASSERT_EQ(zt_detector_create(&dc, &det), ZT_OK) << zt_last_error();
    zt_bundle* bundle = nullptr;
    ASSERT_EQ(zt_bundle_parse(kPad, &bundle), ZT_OK) << zt_last_error();
    zt_camera c;
    zt_camera_init(&c);
    c.fx = cam.fx;
    c.fy = cam.fy;
    c.cx = cam.cx;
    c.cy = cam.cy;
    c.width = cam.width;
    c.height = cam.height;

    int poses = 0, bundles = 0, detections = 0;
    double worst = 0;
    auto frame = [&](const cv::Mat& img) {
        int n = 0;
        if (zt_detector_detect(det, img.data, img.cols, img.rows, static_cast<ptrdiff_t>(img.step),
                               &n) != ZT_OK)
            return;
        detections += n;
        const zt_detection* dets[16];
        for (int i = 0; i < n && i < 16; ++i) {
            dets[i] = zt_detector_get(det, i);
            zt_pose p;
            zt_pose_init(&p);
            const double size = pad.find(dets[i]->family, dets[i]->id)->size;
            if (zt_pose_estimate(&c, dets[i], size, &p) == ZT_OK)
                poses++;
        }
        zt_pose p;
        zt_pose_init(&p);
        int used = 0;
        if (zt_pose_estimate_bundle(&c, bundle, dets, std::min(n, 16), &p, &used) == ZT_OK) {
            bundles++;
            worst = std::max(worst, p.error);
        }
    };
    frame(scenes[0]);  // warm-up
    poses = bundles = detections = 0;
    const long n = allocations_during([&] {
        for (int rep = 0; rep < 2; ++rep)
            for (const auto& s : scenes)
                frame(s);
    });
    EXPECT_EQ(n, 0) << n << " allocations in 6 frames of detection, tag and bundle poses";
    EXPECT_EQ(detections, 24);
    EXPECT_EQ(poses, 24);
    EXPECT_EQ(bundles, 6);
    EXPECT_LT(worst, 0.5);
    std::printf("C API detect + %d tag poses + bundle pose: %.2f allocations per frame\n",
                detections / 6, static_cast<double>(n) / 6);

    // A frame with no tag of the bundle, and a tag too small for a pose: the
    // failures come back as ZT_ERR_INVALID, without allocating once warm.
    zt_detection tiny;
    std::memset(&tiny, 0, sizeof tiny);
    tiny.struct_size = sizeof tiny;
    tiny.family = "tag36h11";
    const double tc[4][2] = {{100, 100}, {101, 100}, {101, 101}, {100, 101}};
    std::memcpy(tiny.corners, tc, sizeof tc);
    auto failures = [&] {
        zt_pose p;
        zt_pose_init(&p);
        int used = 0;
        EXPECT_EQ(zt_pose_estimate_bundle(&c, bundle, nullptr, 0, &p, &used), ZT_ERR_INVALID);
        EXPECT_EQ(zt_pose_estimate(&c, &tiny, 0.1, &p), ZT_ERR_INVALID);
    };
    failures();
    const long nf = allocations_during([&] {
        for (int rep = 0; rep < 4; ++rep)
            failures();
    });
    EXPECT_EQ(nf, 0) << nf << " allocations in 4 failed bundle poses and 4 failed tag poses";
    std::printf("C API failed bundle + tag pose: %.2f allocations per frame\n",
                static_cast<double>(nf) / 4);
    zt_bundle_destroy(bundle);
    zt_detector_destroy(det);
}
