// Reconcile (the original's step 9): of overlapping detections (centres
// closer than a quarter of the mean side, the original's overlapsTooMuch),
// keep the one with fewer corrected bits, then the larger decision margin
// (the original took the observed perimeter). As in apriltag 3, detections
// of any family and id conflict when they overlap: one quad decoded as
// tag36h11 with 0 errors and as tag16h5 with 2 is one tag36h11.
#include <cmath>
#include <cstring>

#include "detect/pipeline.hpp"

namespace zt {
namespace detail {

ReconcileStage::ReconcileStage(const DetectorParams& p, const std::vector<TagFamily>& fams)
    : min_margin_(p.min_margin), fams_(&fams) {}

const std::vector<Detection>& ReconcileStage::run(const DecodeSet& ds) {
    dets_.clear();
    const int nf = ds.families;
    const size_t n = static_cast<size_t>(ds.quads) * nf;
    if (dets_.capacity() < n)
        dets_.reserve(2 * n);
    for (int qi = 0; qi < ds.quads; qi++) {
        for (int f = 0; f < nf; f++) {
            const QuadResult& r = ds.result[static_cast<size_t>(qi) * nf + f];
            if (!r.valid || r.margin < min_margin_)
                continue;
            Detection d;
            d.family = (*fams_)[f].name.c_str();
            d.id = r.id;
            d.hamming = r.hamming;
            d.margin = static_cast<float>(r.margin);
            std::memcpy(d.H, r.H, sizeof d.H);
            for (int k = 0; k < 4; k++) {
                d.corners[k][0] = r.corners[k].x;
                d.corners[k][1] = r.corners[k].y;
            }
            d.center[0] = r.center.x;
            d.center[1] = r.center.y;
            double per = 0;
            for (int k = 0; k < 4; k++)
                per += dist(r.corners[k], r.corners[(k + 1) & 3]);
            const double radius = per / 16;
            bool fresh = true;
            for (Detection& o : dets_) {
                const double dd = std::hypot(o.center[0] - d.center[0], o.center[1] - d.center[1]);
                if (dd >= radius)
                    continue;
                fresh = false;
                if (d.hamming < o.hamming || (d.hamming == o.hamming && d.margin > o.margin))
                    o = d;
                break;
            }
            if (fresh)
                dets_.push_back(d);
        }
    }
    return dets_;
}

}  // namespace detail
}  // namespace zt
