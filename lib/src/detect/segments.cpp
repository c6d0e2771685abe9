// Segments (the original's step 5, lsqFitXYW): a line fitted to each
// cluster's pixels weighted by magnitude, its extent from the pixels'
// projections, its direction chosen by a magnitude-weighted vote so that the
// gradient (dark to light) points to its left. Clusters are fitted in
// parallel, each into its own slot, then compacted in cluster order.
#include <algorithm>
#include <cmath>

#include "detect/pipeline.hpp"

namespace zt {
namespace detail {

SegmentStage::SegmentStage(const DetectorParams& p) : min_length_(p.min_segment_length) {}

bool SegmentStage::fit(const FrameInput& f, const ClusterSet& cl, int c, Segment& s) const {
    const PlanesIn& in = f.planes;
    const uint32_t b = cl.start[c], e = cl.start[c + 1];
    const uint32_t* points = cl.points;
    LineFit fit;
    for (uint32_t i = b; i < e; i++) {
        const int x = points[i] & 0xFFFF, y = points[i] >> 16;
        fit.add(x + 0.5, y + 0.5, in.mag.at(x, y));
    }
    double mx, my, dx, dy;
    if (!fit.solve(mx, my, dx, dy))
        return false;
    double tmin = 1e30, tmax = -1e30;
    for (uint32_t i = b; i < e; i++) {
        const int x = points[i] & 0xFFFF, y = points[i] >> 16;
        const double t = (x + 0.5 - mx) * dx + (y + 0.5 - my) * dy;
        tmin = std::min(tmin, t);
        tmax = std::max(tmax, t);
    }
    const double len = tmax - tmin;
    if (!(len >= min_length_) || len <= 0)
        return false;
    const uint16_t tb = static_cast<uint16_t>(
        static_cast<int32_t>(std::lround(std::atan2(dy, dx) * (32768.0 / kPi))));
    double flip = 0, noflip = 0;
    for (uint32_t i = b; i < e; i++) {
        const int x = points[i] & 0xFFFF, y = points[i] >> 16;
        const int16_t err = static_cast<int16_t>(static_cast<uint16_t>(in.theta.at(x, y) - tb));
        // the gradient should be +pi/2 from the direction
        if (err > 0)
            noflip += in.mag.at(x, y);
        else
            flip += in.mag.at(x, y);
    }
    if (flip > noflip) {
        dx = -dx;
        dy = -dy;
        const double t = tmin;
        tmin = -tmax;
        tmax = -t;
    }
    s.p0 = {mx + tmin * dx, my + tmin * dy};
    s.p1 = {mx + tmax * dx, my + tmax * dy};
    s.theta = std::atan2(dy, dx);
    s.length = len;
    return true;
}

SegmentSet SegmentStage::run(const FrameInput& f, const ClusterSet& c, WorkerPool& pool) {
    fits_.fit(static_cast<size_t>(c.count));
    segs_.fit(static_cast<size_t>(c.count));
    auto one = [&](int i, int) { fits_[i].valid = fit(f, c, i, fits_[i].seg); };
    parallel_for(pool, c.count, one);
    int ns = 0;
    for (int i = 0; i < c.count; i++)
        if (fits_[i].valid)
            segs_[ns++] = fits_[i].seg;
    SegmentSet out;
    out.seg = segs_.data();
    out.count = ns;
    return out;
}

}  // namespace detail
}  // namespace zt
