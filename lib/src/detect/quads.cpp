// Quads (the original's step 7, Quad::search): closed chains of four
// segments, found by a depth-4 search in which the first segment has the
// largest theta, so each loop is found once; corners from adjacent lines'
// intersections; winding, size (min_quad_edge for sides and diagonals) and
// aspect (max_aspect) checks. Dark-inside loops serve the normal families,
// light-inside loops those with a reversed border.
#include <algorithm>
#include <cmath>

#include "detect/pipeline.hpp"

namespace zt {
namespace detail {

QuadStage::QuadStage(const DetectorParams& p, const bool need_pol[2])
    : min_edge_(p.min_quad_edge), max_aspect_(p.max_aspect) {
    need_pol_[0] = need_pol[0];
    need_pol_[1] = need_pol[1];
}

void QuadStage::resize(size_t pixels) {
    max_quads_ = std::max<size_t>(1024, pixels / 64);
}

QuadSet QuadStage::run(const SegmentSet& ss, const ChainSet& cs) {
    const Segment* segs = ss.seg;
    size_t nq = 0;
    int dropped = 0;
    for (int i = 0; i < ss.count; i++) {
        for (int pol = 0; pol < 2; pol++) {
            if (!need_pol_[pol])
                continue;
            const Segment& s0 = segs[i];
            const SegmentLinks& l0 = cs.links[i];
            const uint32_t* c0 = &cs.child[l0.begin[pol]];
            for (uint32_t a = 0; a < l0.count[pol]; a++) {
                const uint32_t j1 = c0[a];
                const Segment& s1 = segs[j1];
                if (s1.theta > s0.theta)
                    continue;
                const SegmentLinks& l1 = cs.links[j1];
                const uint32_t* c1 = &cs.child[l1.begin[pol]];
                for (uint32_t b = 0; b < l1.count[pol]; b++) {
                    const uint32_t j2 = c1[b];
                    const Segment& s2 = segs[j2];
                    if (j2 == static_cast<uint32_t>(i) || s2.theta > s0.theta)
                        continue;
                    const SegmentLinks& l2 = cs.links[j2];
                    const uint32_t* c2 = &cs.child[l2.begin[pol]];
                    for (uint32_t c = 0; c < l2.count[pol]; c++) {
                        const uint32_t j3 = c2[c];
                        const Segment& s3 = segs[j3];
                        if (j3 == static_cast<uint32_t>(i) || j3 == j1 || s3.theta > s0.theta)
                            continue;
                        if (!cs.has_child(static_cast<int>(j3), pol, static_cast<uint32_t>(i)))
                            continue;
                        if (nq >= max_quads_) {
                            dropped++;
                            continue;
                        }
                        quads_.fit_keep(nq + 1, nq);
                        const Segment* path[4] = {&s0, &s1, &s2, &s3};
                        if (make_quad(path, pol, quads_[nq]))
                            nq++;
                    }
                }
            }
        }
    }
    QuadSet out;
    out.quad = quads_.data();
    out.count = static_cast<int>(nq);
    out.dropped = dropped;
    return out;
}

bool QuadStage::make_quad(const Segment* const path[4], int pol, Quad& q) const {
    Vec2 c[4];
    for (int k = 0; k < 4; k++) {
        const Segment& a = *path[k];
        const Segment& b = *path[(k + 1) & 3];
        if (!intersect(a.p0, a.p1, b.p0, b.p1, c[k]))
            return false;
    }
    double tt = 0;
    double t[4];
    for (int k = 0; k < 4; k++) {
        const Vec2& u = c[k];
        const Vec2& v = c[(k + 1) & 3];
        t[k] = std::atan2(v.y - u.y, v.x - u.x);
    }
    for (int k = 0; k < 4; k++)
        tt += wrap_pi(t[(k + 1) & 3] - t[k]);
    // -2 pi for a dark-inside loop, +2 pi for light-inside (loose, as the original)
    if (pol == 0 ? (tt < -7 || tt > -5) : (tt > 7 || tt < 5))
        return false;
    const double d[6] = {dist(c[0], c[1]), dist(c[1], c[2]), dist(c[2], c[3]),
                         dist(c[3], c[0]), dist(c[0], c[2]), dist(c[1], c[3])};
    for (double v : d)
        if (v < min_edge_)
            return false;
    const double dmax = std::max(std::max(d[0], d[1]), std::max(d[2], d[3]));
    const double dmin = std::min(std::min(d[0], d[1]), std::min(d[2], d[3]));
    if (dmax > dmin * max_aspect_)
        return false;
    // counter-clockwise on the image, from the top-left-most corner of the
    // chain: dark-inside chains already are; light-inside ones are reversed
    q.light_inside = pol == 1;
    if (pol == 0) {
        for (int k = 0; k < 4; k++)
            q.p[k] = c[k];
    } else {
        for (int k = 0; k < 4; k++)
            q.p[k] = c[(4 - k) & 3];
    }
    return true;
}

}  // namespace detail
}  // namespace zt
