#include "apriltag_ref.hpp"

#include <cstdlib>
#include <cstring>
#include <map>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/apriltag_pose.h>
}

#include <opencv2/imgproc.hpp>

#include "families.hpp"

namespace zt::testing {
namespace {

// One detector per family and thread, kept: building the quick-decode table of
// a large family takes seconds.
apriltag_detector_t* detector_for(const std::string& family) {
    struct Det {
        apriltag_detector_t* td = nullptr;
        ~Det() {
            if (td)
                apriltag_detector_destroy(td);
        }
    };
    thread_local std::map<std::string, Det> cache;
    Det& slot = cache[family];
    if (!slot.td) {
        apriltag_family_t* fam = render::family(family);
        slot.td = apriltag_detector_create();
        // Two correctable bits, as apriltag's default, except for the very large
        // families whose quick-decode table would then take gigabytes.
        apriltag_detector_add_family_bits(slot.td, fam, fam->ncodes > 4000 ? 1 : 2);
    }
    return slot.td;
}

// Debian's libapriltag exports neither matd_create nor matd_destroy; matd_t is
// one allocation with a flexible array, so these are theirs.
matd_t* matd_new(int rows, int cols) {
    auto* m = static_cast<matd_t*>(std::calloc(1, sizeof(matd_t) + sizeof(double) * rows * cols));
    m->nrows = static_cast<unsigned>(rows);
    m->ncols = static_cast<unsigned>(cols);
    return m;
}

std::vector<RefDetection> run(const Image<uint8_t>& img, const std::string& family,
                              double quad_decimate, const double* tag_size,
                              const CameraModel* cam) {
    apriltag_detector_t* td = detector_for(family);
    td->quad_decimate = static_cast<float>(quad_decimate);
    td->quad_sigma = 0;
    td->nthreads = 1;
    td->refine_edges = true;
    image_u8_t im{img.width(), img.height(), static_cast<int32_t>(img.stride()),
                  const_cast<uint8_t*>(img.data())};
    zarray_t* dets = apriltag_detector_detect(td, &im);
    std::vector<RefDetection> out;
    for (int i = 0; i < zarray_size(dets); ++i) {
        apriltag_detection_t* d;
        zarray_get(dets, i, &d);
        RefDetection r;
        r.family = d->family->name;
        r.id = d->id;
        r.hamming = d->hamming;
        r.margin = d->decision_margin;
        for (int k = 0; k < 4; ++k)
            r.corners[k] = {d->p[k][0], d->p[k][1]};
        r.center = {d->c[0], d->c[1]};
        if (tag_size && cam) {
            apriltag_detection_t dd = *d;
            matd_t* H = nullptr;
            if (cam->dist.any()) {
                // Undistorted corners in the ideal pinhole, homography from them.
                std::vector<cv::Point2d> tagc = {{-1, 1}, {1, 1}, {1, -1}, {-1, -1}}, imc;
                for (int k = 0; k < 4; ++k) {
                    double x, y;
                    cam->unproject(d->p[k][0] - kApriltagPixelOffset,
                                   d->p[k][1] - kApriltagPixelOffset, x, y);
                    dd.p[k][0] = cam->fx * x + cam->cx + kApriltagPixelOffset;
                    dd.p[k][1] = cam->fy * y + cam->cy + kApriltagPixelOffset;
                    imc.emplace_back(dd.p[k][0], dd.p[k][1]);
                }
                const cv::Mat Hc =
                    cv::getPerspectiveTransform(std::vector<cv::Point2f>(tagc.begin(), tagc.end()),
                                                std::vector<cv::Point2f>(imc.begin(), imc.end()));
                H = matd_new(3, 3);
                for (int k = 0; k < 9; ++k)
                    H->data[k] = Hc.at<double>(k / 3, k % 3);
                dd.H = H;
            }
            apriltag_detection_info_t info{&dd,
                                           *tag_size,
                                           cam->fx,
                                           cam->fy,
                                           cam->cx + kApriltagPixelOffset,
                                           cam->cy + kApriltagPixelOffset};
            apriltag_pose_t pose{nullptr, nullptr};
            r.pose_error = estimate_tag_pose(&info, &pose);
            if (pose.R && pose.t) {
                r.has_pose = true;
                for (int k = 0; k < 9; ++k)
                    r.R[k] = pose.R->data[k];
                for (int k = 0; k < 3; ++k)
                    r.t[k] = pose.t->data[k];
            }
            std::free(pose.R);
            std::free(pose.t);
            std::free(H);
        }
        out.push_back(r);
    }
    apriltag_detections_destroy(dets);
    return out;
}

}  // namespace

std::vector<RefDetection> apriltag_detect(const Image<uint8_t>& img, const std::string& family,
                                          double quad_decimate) {
    return run(img, family, quad_decimate, nullptr, nullptr);
}

std::vector<RefDetection> apriltag_detect_pose(const Image<uint8_t>& img, const std::string& family,
                                               double tag_size, const CameraModel& cam,
                                               double quad_decimate) {
    return run(img, family, quad_decimate, &tag_size, &cam);
}

}  // namespace zt::testing
