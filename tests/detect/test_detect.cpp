// Detection on rendered scenes: ids, corners against ground truth, agreement
// with libapriltag, false positives, threads, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/detector.hpp>
#include <zynqtag/error.hpp>

#include "scene.hpp"

extern "C" {
#include <apriltag.h>
}

using zt_test::Corners;
using zt_test::TagPlacement;

namespace {

zt::GrayView view(const cv::Mat& m) { return {m.data, m.cols, m.rows, static_cast<std::ptrdiff_t>(m.step)}; }

struct AtDet {
    int id;
    double c[4][2];
    double margin;
};

std::vector<AtDet> apriltag_detect(const std::string& fam_name, const cv::Mat& img, float decimate = 1) {
    apriltag_family_t* fam = zt_test::create_family(fam_name);
    apriltag_detector_t* td = apriltag_detector_create();
    apriltag_detector_add_family_bits(td, fam, 2);
    td->quad_decimate = decimate;
    td->nthreads = 1;
    image_u8_t im = {img.cols, img.rows, static_cast<int32_t>(img.step), img.data};
    zarray_t* dets = apriltag_detector_detect(td, &im);
    std::vector<AtDet> out;
    for (int i = 0; i < zarray_size(dets); i++) {
        apriltag_detection_t* d;
        zarray_get(dets, i, &d);
        AtDet a;
        a.id = d->id;
        a.margin = d->decision_margin;
        for (int k = 0; k < 4; k++) {
            a.c[k][0] = d->p[k][0];
            a.c[k][1] = d->p[k][1];
        }
        out.push_back(a);
    }
    apriltag_detections_destroy(dets);
    apriltag_detector_destroy(td);
    zt_test::destroy_family(fam_name, fam);
    return out;
}

double corner_err(const double a[4][2], const Corners& b) {
    double e = 0;
    for (int k = 0; k < 4; k++) e = std::max(e, std::hypot(a[k][0] - b[k][0], a[k][1] - b[k][1]));
    return e;
}

[[maybe_unused]] const zt::Detection* find(const std::vector<zt::Detection>& d, const std::string& fam, int id) {
    for (const zt::Detection& x : d)
        if (fam == x.family && x.id == id) return &x;
    return nullptr;
}

}  // namespace

TEST(Detect, SingleTagCornersAndApriltagAgreement) {
    zt_test::SceneOptions o;
    TagPlacement t;
    t.id = 7;
    t.corners = zt_test::place(320.3, 240.7, 120, 0.3);
    const cv::Mat img = zt_test::render({t}, o);
    zt::Detector det({"tag36h11"});
    const auto& d = det.detect(view(img));
    ASSERT_EQ(d.size(), 1u);
    EXPECT_EQ(d[0].id, 7);
    EXPECT_EQ(d[0].hamming, 0);
    const double err = corner_err(d[0].corners, t.corners);
    std::printf("zynqtag corner error %.4f px\n", err);
    EXPECT_LT(err, 0.1);
    const auto at = apriltag_detect("tag36h11", img);
    ASSERT_EQ(at.size(), 1u);
    EXPECT_EQ(at[0].id, 7);
    Corners atc;
    for (int k = 0; k < 4; k++) atc[k] = {at[0].c[k][0], at[0].c[k][1]};
    const double err_at = corner_err(at[0].c, t.corners);
    std::printf("apriltag corner error %.4f px, zynqtag vs apriltag %.4f px\n", err_at, corner_err(d[0].corners, atc));
    EXPECT_LT(corner_err(d[0].corners, atc), 0.5);
}
