#include "detect/geometry.hpp"

#include <algorithm>

namespace zt {
namespace detail {

bool homography4(const Vec2 src[4], const Vec2 dst[4], double H[9]) {
    double A[8][9];
    for (int k = 0; k < 4; k++) {
        const double x = src[k].x, y = src[k].y, u = dst[k].x, v = dst[k].y;
        const double r0[9] = {x, y, 1, 0, 0, 0, -x * u, -y * u, u};
        const double r1[9] = {0, 0, 0, x, y, 1, -x * v, -y * v, v};
        std::copy(r0, r0 + 9, A[2 * k]);
        std::copy(r1, r1 + 9, A[2 * k + 1]);
    }
    for (int c = 0; c < 8; c++) {
        int piv = c;
        for (int r = c + 1; r < 8; r++)
            if (std::fabs(A[r][c]) > std::fabs(A[piv][c]))
                piv = r;
        if (!(std::fabs(A[piv][c]) > 1e-12))
            return false;
        if (piv != c)
            for (int j = 0; j < 9; j++)
                std::swap(A[c][j], A[piv][j]);
        for (int r = c + 1; r < 8; r++) {
            const double f = A[r][c] / A[c][c];
            for (int j = c; j < 9; j++)
                A[r][j] -= f * A[c][j];
        }
    }
    double h[8];
    for (int c = 7; c >= 0; c--) {
        double s = A[c][8];
        for (int j = c + 1; j < 8; j++)
            s -= A[c][j] * h[j];
        h[c] = s / A[c][c];
    }
    for (int k = 0; k < 8; k++)
        H[k] = h[k];
    H[8] = 1;
    for (int k = 0; k < 9; k++)
        if (!std::isfinite(H[k]))
            return false;
    return true;
}

namespace {

constexpr double kStep = 0.25;  // profile sample spacing across the side, px
constexpr int kMaxProfile = 33;
// Edge points per side: one every half pixel along the side, at most
// kMaxPtsLast in the last pass and kMaxPtsEarly in the passes before it,
// spread evenly beyond that. Each point costs a profile across the side; a
// line fitted through 128 points of a long side is as good as through its
// hundreds (the renders of DetectRates and zynqtag-bench pose: corner errors
// within 0.001 px of 400 points' in the mean, pose errors within 2 %), and the
// earlier passes only bring the side into the last pass's window (32 points
// there moved the last pass's result: p95 translation error up 5 %).
constexpr double kPointSpacing = 0.5;
constexpr int kMaxPtsEarly = 64;
constexpr int kMaxPtsLast = 128;

// Fits a line to the edge across the side a -> b. outward = unit normal
// pointing out of the quad; sign = +1 if the image gets lighter outward.
// max_pts: at most this many points along the side (<= kMaxPtsLast).
bool refine_side(const GrayView& im, const Vec2& a, const Vec2& b, double sign, double range,
                 int max_pts, Vec2& l0, Vec2& l1) {
    const double L = dist(a, b);
    if (!(L > 2))
        return false;
    const double ux = (b.x - a.x) / L, uy = (b.y - a.y) / L;
    const double nx = -uy, ny = ux;  // outward for a counter-clockwise quad
    // keep away from the corners, where the neighbouring sides' edges bend
    // the profile
    const double margin = std::min(0.25 * L, std::max(1.5, 0.06 * L));
    const double span = L - 2 * margin;
    const int npts = std::clamp(static_cast<int>(span / kPointSpacing) + 1, 2, max_pts);
    const int nprof = std::min(kMaxProfile, static_cast<int>(2 * range / kStep) + 1);
    double prof[kMaxProfile];
    double pxs[kMaxPtsLast], pys[kMaxPtsLast], pws[kMaxPtsLast];
    // the profile's offsets across the side, the same for every point
    double ox[kMaxProfile], oy[kMaxProfile];
    for (int k = 0; k < nprof; k++) {
        const double n = -range + k * kStep;
        ox[k] = n * nx;
        oy[k] = n * ny;
    }
    int used = 0;
    for (int i = 0; i < npts; i++) {
        const double t = margin + span * (npts == 1 ? 0.5 : static_cast<double>(i) / (npts - 1));
        const double qx = a.x + ux * t, qy = a.y + uy * t;
        bool ok = true;
        // The sample positions move monotonically along the profile (n, and
        // each rounding step, is monotonic), so when both ends are inside the
        // image every sample is: sample_bilinear's checks would all pass.
        const double fx0 = qx + ox[0] - 0.5, fx1 = qx + ox[nprof - 1] - 0.5;
        const double fy0 = qy + oy[0] - 0.5, fy1 = qy + oy[nprof - 1] - 0.5;
        if (std::min(fx0, fx1) >= 0 && std::min(fy0, fy1) >= 0 &&
            std::max(fx0, fx1) < im.width - 1 && std::max(fy0, fy1) < im.height - 1) {
            for (int k = 0; k < nprof; k++)
                prof[k] = bilinear_inside(im, (qx + ox[k]) - 0.5, (qy + oy[k]) - 0.5);
        } else {
            for (int k = 0; k < nprof; k++) {
                prof[k] = sample_bilinear(im, qx + ox[k], qy + oy[k]);
                if (prof[k] < 0) {
                    ok = false;
                    break;
                }
            }
        }
        if (!ok)
            continue;
        // derivative across the edge, positive in the expected polarity
        int kmax = -1;
        double dmax = 0;
        for (int k = 0; k + 1 < nprof; k++) {
            const double d = sign * (prof[k + 1] - prof[k]);
            if (d > dmax) {
                dmax = d;
                kmax = k;
            }
        }
        if (kmax < 0 || dmax < 1.0)
            continue;
        const double floor_v = 0.1 * dmax;
        int lo = kmax, hi = kmax;
        while (lo > 0 && sign * (prof[lo] - prof[lo - 1]) > floor_v)
            lo--;
        while (hi + 2 < nprof && sign * (prof[hi + 2] - prof[hi + 1]) > floor_v)
            hi++;
        double m0 = 0, m1 = 0;
        for (int k = lo; k <= hi; k++) {
            const double d = sign * (prof[k + 1] - prof[k]);
            m0 += d;
            m1 += d * (-range + (k + 0.5) * kStep);
        }
        const double n0 = m1 / m0;
        pxs[used] = qx + n0 * nx;
        pys[used] = qy + n0 * ny;
        pws[used] = m0;
        used++;
    }
    // weighted total least squares; then once more without the points far
    // from the line (noise peaks, a neighbouring edge caught by the window)
    double mx = 0, my = 0, dx = ux, dy = uy;
    for (int round = 0; round < 2; round++) {
        double thr = 1e30;
        if (round == 1) {
            double ss = 0, sw0 = 0;
            for (int i = 0; i < used; i++) {
                const double r = (pxs[i] - mx) * -dy + (pys[i] - my) * dx;
                ss += pws[i] * r * r;
                sw0 += pws[i];
            }
            thr = std::max(0.3, 2.5 * std::sqrt(ss / sw0));
        }
        LineFit fit;
        int n = 0;
        for (int i = 0; i < used; i++) {
            if (round == 1 && std::fabs((pxs[i] - mx) * -dy + (pys[i] - my) * dx) > thr)
                continue;
            fit.add(pxs[i], pys[i], pws[i]);
            n++;
        }
        if (n < 2 || !fit.solve(mx, my, dx, dy))
            return false;
        if (dx * ux + dy * uy < 0) {
            dx = -dx;
            dy = -dy;
        }
    }
    l0 = {mx - dx, my - dy};
    l1 = {mx + dx, my + dy};
    return std::isfinite(mx) && std::isfinite(my);
}

}  // namespace

double quad_min_side(const Vec2 c[4]) {
    double m = 1e30;
    for (int k = 0; k < 4; k++)
        m = std::min(m, dist(c[k], c[(k + 1) & 3]));
    return m;
}

bool refine_quad_pass(const GrayView& im, Vec2 c[4], bool light_inside, int pass, double minside) {
    const double sign = light_inside ? -1.0 : 1.0;
    const double range = pass == 0 ? 2.0 : 1.25;
    const int max_pts = pass + 1 < kRefinePasses ? kMaxPtsEarly : kMaxPtsLast;
    Vec2 l0[4], l1[4];
    bool ok[4];
    for (int k = 0; k < 4; k++)
        ok[k] = refine_side(im, c[k], c[(k + 1) & 3], sign, range, max_pts, l0[k], l1[k]);
    Vec2 nc[4];
    for (int k = 0; k < 4; k++) {
        const int prev = (k + 3) & 3;
        Vec2 a0 = ok[prev] ? l0[prev] : c[prev], a1 = ok[prev] ? l1[prev] : c[k];
        Vec2 b0 = ok[k] ? l0[k] : c[k], b1 = ok[k] ? l1[k] : c[(k + 1) & 3];
        if (!intersect(a0, a1, b0, b1, nc[k]))
            return false;
        // a refinement that moves a corner far is a wrong edge, not a better one
        if (dist(nc[k], c[k]) > std::max(1.0, 0.25 * minside))
            return false;
    }
    for (int k = 0; k < 4; k++)
        c[k] = nc[k];
    return true;
}

void refine_quad(const GrayView& im, Vec2 c[4], bool light_inside) {
    const double minside = quad_min_side(c);
    for (int pass = 0; pass < kRefinePasses; pass++)
        if (!refine_quad_pass(im, c, light_inside, pass, minside))
            return;
}

void draw_line(const Plane8& im, const Vec2& a, const Vec2& b, uint8_t v) {
    const double L = dist(a, b);
    const int n = static_cast<int>(std::min(4096.0, std::ceil(L * 2))) + 1;
    for (int i = 0; i <= n; i++) {
        const double t = static_cast<double>(i) / n;
        const double x = a.x + (b.x - a.x) * t, y = a.y + (b.y - a.y) * t;
        if (!(x >= 0 && y >= 0))
            continue;
        const int ix = static_cast<int>(x), iy = static_cast<int>(y);
        if (ix < im.width && iy < im.height)
            im.at(ix, iy) = v;
    }
}

}  // namespace detail
}  // namespace zt
