// Small geometry for the detector: points, line intersection, homographies,
// bilinear sampling in apriltag 3's pixel convention (pixel (x, y) covers
// [x, x+1) x [y, y+1), its centre at (x + 0.5, y + 0.5)), and the sub-pixel
// refinement of quad sides.
#pragma once

#include <cmath>

#include <zynqtag/image.hpp>

namespace zt {
namespace detail {

struct Vec2 {
    double x, y;  // trivial, so frame-size buffers of points need no zero fill
};

inline double dist(const Vec2& a, const Vec2& b) {
    return std::hypot(a.x - b.x, a.y - b.y);
}

// Intersection of the infinite lines a0-a1 and b0-b1; false when parallel.
inline bool intersect(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1, Vec2& out) {
    const double ux = a1.x - a0.x, uy = a1.y - a0.y;
    const double vx = b1.x - b0.x, vy = b1.y - b0.y;
    const double den = ux * vy - uy * vx;
    const double lu = std::hypot(ux, uy), lv = std::hypot(vx, vy);
    if (!(std::fabs(den) > 1e-9 * lu * lv) || lu == 0 || lv == 0)
        return false;
    const double t = ((b0.x - a0.x) * vy - (b0.y - a0.y) * vx) / den;
    out = {a0.x + t * ux, a0.y + t * uy};
    return std::isfinite(out.x) && std::isfinite(out.y);
}

// Weighted total least squares line fit (the original's lsqFitXYW): the
// weighted mean and the principal axis of the weighted scatter.
struct LineFit {
    double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
    void add(double x, double y, double w) {
        sw += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
        syy += w * y * y;
    }
    // Mean (mx, my) and unit direction (dx, dy); false without weight.
    bool solve(double& mx, double& my, double& dx, double& dy) const {
        if (!(sw > 0))
            return false;
        mx = sx / sw;
        my = sy / sw;
        const double cxx = sxx / sw - mx * mx, cxy = sxy / sw - mx * my, cyy = syy / sw - my * my;
        const double ang = 0.5 * std::atan2(2 * cxy, cxx - cyy);
        dx = std::cos(ang);
        dy = std::sin(ang);
        return std::isfinite(mx) && std::isfinite(my);
    }
};

// H (row-major 3x3) mapping tag coordinates src[k] to image points dst[k],
// exact through the four correspondences (8x8 system, partial pivoting).
bool homography4(const Vec2 src[4], const Vec2 dst[4], double H[9]);

inline Vec2 project(const double H[9], double x, double y) {
    const double w = H[6] * x + H[7] * y + H[8];
    return {(H[0] * x + H[1] * y + H[2]) / w, (H[3] * x + H[4] * y + H[5]) / w};
}

// Bilinear value at image point (px, py), -1 outside (apriltag 3's
// value_for_pixel).
// The interpolation itself, at fx = px - 0.5, fy = py - 0.5 (pixel centres
// at integers) inside the image: fx, fy >= 0, floor(fx) + 1 < width,
// floor(fy) + 1 < height.
inline double bilinear_inside(const GrayView& im, double fx, double fy) {
    const int x1 = static_cast<int>(fx), y1 = static_cast<int>(fy);
    const double ax = fx - x1, ay = fy - y1;
    const uint8_t* r0 = im.row(y1);
    const uint8_t* r1 = im.row(y1 + 1);
    return (r0[x1] * (1 - ax) + r0[x1 + 1] * ax) * (1 - ay) +
           (r1[x1] * (1 - ax) + r1[x1 + 1] * ax) * ay;
}

inline double sample_bilinear(const GrayView& im, double px, double py) {
    const double fx = px - 0.5, fy = py - 0.5;
    if (!(fx >= 0) || !(fy >= 0))
        return -1;
    const int x1 = static_cast<int>(fx), y1 = static_cast<int>(fy);
    if (x1 + 1 >= im.width || y1 + 1 >= im.height)
        return -1;
    return bilinear_inside(im, fx, fy);
}

// Moves each side of the quad c[4] (counter-clockwise on the image) onto the
// image's edge: points along the side are located at the centroid of the
// intensity derivative across it, a line is fitted to them, and the corners
// become the intersections of adjacent refined sides. light_inside: the quad
// is lighter than its outside. Leaves c unchanged where refinement fails.
void refine_quad(const GrayView& im, Vec2 c[4], bool light_inside);

// refine_quad pass by pass: kRefinePasses passes, the first looking 2 px to
// either side of each side, the others 1.25 px; minside is the shortest side
// of the corners before the first pass (quad_min_side). A pass that fails
// leaves c unchanged and returns false, and refine_quad makes no further pass.
constexpr int kRefinePasses = 3;
double quad_min_side(const Vec2 c[4]);
bool refine_quad_pass(const GrayView& im, Vec2 c[4], bool light_inside, int pass, double minside);

// A line segment drawn into a debug picture.
void draw_line(const Plane8& im, const Vec2& a, const Vec2& b, uint8_t v);

}  // namespace detail
}  // namespace zt
