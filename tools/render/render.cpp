// zt_render: the sampler (see render.hpp for the model).
//
// Cost control without losing exactness: every pixel corner of the image gets
// a label, the visible surface under it (an occluder, a tag cell, a clutter
// polygon or the background). A pixel whose four corners carry the same label
// lies inside one convex region (tag cells and occluders are convex pieces
// under a homography) and is uniform; it is sampled once. Pixels that an
// outline (tag extent, polygon edge) passes through, and pixels holding a
// polygon vertex, are always supersampled, which covers the regions that are
// not convex (background, clutter) and features smaller than a pixel.
#include "render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "families.hpp"
#include "zynqtag/error.hpp"

namespace zt::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

// One tag ready for sampling.
struct TagGeom {
    double H[9];     // tag plane (a, b, 1) -> normalized camera ray
    double Hinv[9];  // ray -> tag plane
    double R[9];
    double t[3];
    double size;
    int wab, tw, border_start;
    double margin;
    std::vector<uint8_t> tex;  // tw * tw gray values from apriltag_to_image()
    // Image bounding box of the whole extent (texture plus margin), padded:
    // samples outside it cannot see the tag.
    double bb[4] = {
        -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
        std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
};

// Rolling shutter: the sideways shift of the tags at image row v.
double rolling_shift(const Scene& s, double v) {
    return s.rolling_px * (v - (s.camera.height - 1) / 2.0) / s.camera.height;
}

void mat3_inv(const double* m, double* out) {
    const double a = m[0], b = m[1], c = m[2], d = m[3], e = m[4], f = m[5], g = m[6], h = m[7],
                 i = m[8];
    const double A = e * i - f * h, B = -(d * i - f * g), C = d * h - e * g;
    const double det = a * A + b * B + c * C;
    if (std::abs(det) < 1e-300)
        throw InvalidArgument("render: tag plane passes through the camera centre");
    const double s = 1.0 / det;
    out[0] = A * s;
    out[1] = -(b * i - c * h) * s;
    out[2] = (b * f - c * e) * s;
    out[3] = B * s;
    out[4] = (a * i - c * g) * s;
    out[5] = -(a * f - c * d) * s;
    out[6] = C * s;
    out[7] = -(a * h - b * g) * s;
    out[8] = (a * e - b * d) * s;
}

// What a ray (normalized x, y) sees on one tag: -1 for nothing, else a cell
// label, and its gray level through `gray`.
struct Hit {
    int label = -1;
    double depth = std::numeric_limits<double>::infinity();
    double gray = 0;
};

Hit hit_tag(const TagGeom& g, double x, double y, double black, double white) {
    Hit h;
    const double* M = g.Hinv;
    const double w = M[6] * x + M[7] * y + M[8];
    if (w == 0)
        return h;
    const double a = (M[0] * x + M[1] * y + M[2]) / w;
    const double b = (M[3] * x + M[4] * y + M[5]) / w;
    const double depth = g.R[6] * a + g.R[7] * b + g.t[2];
    if (!(depth > 0))
        return h;
    // Cell coordinates in the total_width texture.
    const double cu = (a / g.size + 0.5) * g.wab + g.border_start;
    const double cv = (b / g.size + 0.5) * g.wab + g.border_start;
    const double lo = -g.margin, hi = g.tw + g.margin;
    if (!(cu >= lo && cu < hi && cv >= lo && cv < hi))
        return h;
    h.depth = depth;
    // Which side the camera sees: the tag's +z points into the tag, away from a
    // camera that sees the print. Ray direction (x, y, 1) dotted with z_tag.
    const bool front = (g.R[2] * x + g.R[5] * y + g.R[8]) > 0;
    if (!front) {
        h.label = 1 << 20;  // the blank back of the paper
        h.gray = white;
        return h;
    }
    if (cu >= 0 && cu < g.tw && cv >= 0 && cv < g.tw) {
        const int iu = std::min(static_cast<int>(cu), g.tw - 1);
        const int iv = std::min(static_cast<int>(cv), g.tw - 1);
        h.label = iv * g.tw + iu;
        h.gray = black + (white - black) * g.tex[static_cast<std::size_t>(iv * g.tw + iu)] / 255.0;
    } else {
        // The margin ring: one label per side is enough (each side is convex).
        h.label = (1 << 19) + (cu < 0 ? 1 : 0) + (cu >= g.tw ? 2 : 0) + (cv < 0 ? 4 : 0) +
                  (cv >= g.tw ? 8 : 0);
        h.gray = white;
    }
    return h;
}

bool inside_polygon(const Polygon& p, double u, double v) {
    bool in = false;
    const std::size_t n = p.points.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
        const double xi = p.points[i][0], yi = p.points[i][1];
        const double xj = p.points[j][0], yj = p.points[j][1];
        if ((yi > v) != (yj > v) && u < (xj - xi) * (v - yi) / (yj - yi) + xi)
            in = !in;
    }
    return in;
}

class Sampler {
  public:
    Sampler(const Scene& s, std::vector<TagGeom>& tags, const cv::Mat& bg)
        : s_(s), tags_(tags), bg_(bg) {}

    // Label and gray level at pixel position (u, v), OpenCV convention; (px, py)
    // is the pixel that holds it (for a background picture).
    int64_t sample(double u, double v, int px, int py, double& gray) const {
        for (std::size_t k = s_.occluders.size(); k-- > 0;) {
            if (inside_polygon(s_.occluders[k], u, v)) {
                gray = s_.occluders[k].gray;
                return -2 - static_cast<int64_t>(k);
            }
        }
        double x, y;
        if (s_.camera.unproject(u - rolling_shift(s_, v), v, x, y)) {
            Hit best;
            std::size_t which = 0;
            for (std::size_t k = 0; k < tags_.size(); ++k) {
                const double* bb = tags_[k].bb;
                if (u < bb[0] || v < bb[1] || u > bb[2] || v > bb[3])
                    continue;
                const Hit h = hit_tag(tags_[k], x, y, s_.black, s_.white);
                if (h.label >= 0 && h.depth < best.depth) {
                    best = h;
                    which = k;
                }
            }
            if (best.label >= 0) {
                gray = best.gray;
                return (static_cast<int64_t>(which) << 24) + best.label;
            }
        }
        for (std::size_t k = s_.clutter.size(); k-- > 0;) {
            if (inside_polygon(s_.clutter[k], u, v)) {
                gray = s_.clutter[k].gray;
                return (int64_t{1} << 40) + static_cast<int64_t>(k);
            }
        }
        gray = bg_.empty() ? s_.background : static_cast<double>(bg_.at<uint8_t>(py, px));
        return -1;
    }

  private:
    const Scene& s_;
    std::vector<TagGeom>& tags_;
    const cv::Mat& bg_;
};

// Marks the pixels that the segment p -> q passes through, with their
// 8-neighbours (conservative), in a W x H mask.
void mark_segment(std::vector<uint8_t>& mask, int W, int H, double u0, double v0, double u1,
                  double v1) {
    const double len = std::hypot(u1 - u0, v1 - v0);
    if (!std::isfinite(len))
        return;
    // Clip the walk to the image (with a margin) so far-away segments stay cheap.
    const int steps = static_cast<int>(std::min(len * 4.0, 4.0 * (W + H) * 4.0)) + 1;
    for (int i = 0; i <= steps; ++i) {
        const double f = static_cast<double>(i) / steps;
        const double u = u0 + (u1 - u0) * f, v = v0 + (v1 - v0) * f;
        const int pu = static_cast<int>(std::floor(u + 0.5)),
                  pv = static_cast<int>(std::floor(v + 0.5));
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const int x = pu + dx, y = pv + dy;
                if (x >= 0 && x < W && y >= 0 && y < H)
                    mask[static_cast<std::size_t>(y) * W + x] = 1;
            }
    }
}

// Camera-frame point of tag-plane point (a, b).
void tag_to_cam(const TagGeom& g, double a, double b, double* X) {
    for (int r = 0; r < 3; ++r)
        X[r] = g.R[3 * r] * a + g.R[3 * r + 1] * b + g.t[r];
}

bool project_point(const CameraModel& cam, const double* X, double& u, double& v) {
    if (!(X[2] > 1e-9))
        return false;
    cam.project(X[0] / X[2], X[1] / X[2], u, v);
    return std::isfinite(u) && std::isfinite(v);
}

// Where the tag-plane point (a, b) lands in the image (OpenCV convention),
// rolling shutter included.
bool tag_to_image(const Scene& s, const TagGeom& g, double a, double b, double& u, double& v) {
    double X[3];
    tag_to_cam(g, a, b, X);
    if (!project_point(s.camera, X, u, v))
        return false;
    u += rolling_shift(s, v);
    return true;
}

void check_scene(const Scene& s) {
    s.camera.validate();
    if (s.camera.width <= 0 || s.camera.height <= 0 || s.camera.width > 16384 ||
        s.camera.height > 16384)
        throw InvalidArgument("render: image size must be 1..16384 pixels per side");
    if (s.supersample < 1 || s.supersample > 64)
        throw InvalidArgument("render: supersample must be 1..64");
    for (const TagSpec& t : s.tags) {
        if (!(t.size > 0) || !std::isfinite(t.size))
            throw InvalidArgument("render: tag size must be positive");
        if (!(t.margin >= 0))
            throw InvalidArgument("render: tag margin must be >= 0");
        for (double x : t.pose.R)
            if (!std::isfinite(x))
                throw InvalidArgument("render: non-finite rotation");
        for (double x : t.pose.t)
            if (!std::isfinite(x))
                throw InvalidArgument("render: non-finite translation");
    }
    for (const auto* polys : {&s.clutter, &s.occluders})
        for (const Polygon& p : *polys)
            if (p.points.size() < 3)
                throw InvalidArgument("render: a polygon needs at least 3 points");
    if (s.blur_sigma < 0 || s.noise_sigma < 0 || s.motion_px < 0 || s.shot_noise < 0)
        throw InvalidArgument("render: blur, noise and motion must be >= 0");
    if (!(s.vignette >= 0 && s.vignette <= 1))
        throw InvalidArgument("render: vignette must be 0..1");
    if (!std::isfinite(s.rolling_px))
        throw InvalidArgument("render: rolling shutter shift must be finite");
    if (s.jpeg_quality < 0 || s.jpeg_quality > 100)
        throw InvalidArgument("render: JPEG quality must be 1..100 (0: none)");
    for (const Polygon& p : s.shadows) {
        if (p.points.size() < 3)
            throw InvalidArgument("render: a polygon needs at least 3 points");
        if (!(p.gray >= 0 && p.gray <= 1))
            throw InvalidArgument("render: a shadow's gain must be 0..1");
    }
}

bool segments_cross(const std::array<double, 2>& a, const std::array<double, 2>& b,
                    const std::array<double, 2>& c, const std::array<double, 2>& d) {
    auto orient = [](const std::array<double, 2>& p, const std::array<double, 2>& q,
                     const std::array<double, 2>& r) {
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
    };
    const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a),
                 o4 = orient(c, d, b);
    return ((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0));
}

bool polygons_overlap(const Polygon& p, const Polygon& q) {
    const std::size_t n = p.points.size(), m = q.points.size();
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < m; ++j)
            if (segments_cross(p.points[i], p.points[(i + 1) % n], q.points[j],
                               q.points[(j + 1) % m]))
                return true;
    return inside_polygon(p, q.points[0][0], q.points[0][1]) ||
           inside_polygon(q, p.points[0][0], p.points[0][1]);
}

TagGeom make_geom(const TagSpec& spec) {
    apriltag_family_t* fam = family(spec.family);
    if (spec.id < 0 || static_cast<uint32_t>(spec.id) >= fam->ncodes)
        throw InvalidArgument("render: " + spec.family + " has ids 0.." +
                              std::to_string(fam->ncodes - 1) + ", not " + std::to_string(spec.id));
    TagGeom g;
    std::copy(spec.pose.R.begin(), spec.pose.R.end(), g.R);
    std::copy(spec.pose.t.begin(), spec.pose.t.end(), g.t);
    for (int r = 0; r < 3; ++r) {
        g.H[3 * r] = g.R[3 * r];
        g.H[3 * r + 1] = g.R[3 * r + 1];
        g.H[3 * r + 2] = g.t[r];
    }
    mat3_inv(g.H, g.Hinv);
    g.size = spec.size;
    g.wab = fam->width_at_border;
    g.tw = fam->total_width;
    g.border_start = (g.tw - g.wab) / 2;
    g.margin = spec.margin;
    image_u8_t* im = apriltag_to_image(fam, static_cast<uint32_t>(spec.id));
    g.tex.resize(static_cast<std::size_t>(g.tw) * g.tw);
    for (int y = 0; y < g.tw; ++y)
        for (int x = 0; x < g.tw; ++x)
            g.tex[static_cast<std::size_t>(y * g.tw + x)] = im->buf[y * im->stride + x];
    // Debian's libapriltag does not export image_u8_destroy(); this is its body.
    free(im->buf);
    free(im);
    return g;
}

}  // namespace

std::array<double, 9> rotation_from_rvec(double rx, double ry, double rz) {
    const double th = std::sqrt(rx * rx + ry * ry + rz * rz);
    if (th < 1e-300)
        return {1, 0, 0, 0, 1, 0, 0, 0, 1};
    const double x = rx / th, y = ry / th, z = rz / th;
    const double c = std::cos(th), s = std::sin(th), C = 1 - c;
    return {c + x * x * C,     x * y * C - z * s, x * z * C + y * s,
            y * x * C + z * s, c + y * y * C,     y * z * C - x * s,
            z * x * C - y * s, z * y * C + x * s, c + z * z * C};
}

Rendered render(const Scene& s) {
    check_scene(s);
    const int W = s.camera.width, H = s.camera.height;

    std::vector<TagGeom> tags;
    for (const TagSpec& spec : s.tags)
        tags.push_back(make_geom(spec));

    cv::Mat bg;
    if (!s.background_image.empty()) {
        cv::Mat src = cv::imread(s.background_image, cv::IMREAD_GRAYSCALE);
        if (src.empty())
            throw IoError(s.background_image + ": cannot read background picture");
        cv::resize(src, bg, cv::Size(W, H), 0, 0, cv::INTER_AREA);
    }

    // Pixels that always get supersampled.
    std::vector<uint8_t> ss(static_cast<std::size_t>(W) * H, 0);
    for (TagGeom& g : tags) {
        // The outline of the tag's whole extent (texture plus margin), finely
        // subdivided so distortion's curvature is followed.
        const double lo = (-g.border_start - g.margin) / g.wab - 0.5;
        const double hi = (g.tw - g.border_start + g.margin) / g.wab - 0.5;
        const double ca[4][2] = {{lo, lo}, {hi, lo}, {hi, hi}, {lo, hi}};
        const int kSub = s.camera.dist.any() ? 256 : 1;
        bool behind = false;
        double bb[4] = {
            std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
            -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
        for (int e = 0; e < 4 && !behind; ++e) {
            double pu = 0, pv = 0;
            for (int i = 0; i <= kSub; ++i) {
                const double f = static_cast<double>(i) / kSub;
                const double a = (ca[e][0] + (ca[(e + 1) % 4][0] - ca[e][0]) * f) * g.size;
                const double b = (ca[e][1] + (ca[(e + 1) % 4][1] - ca[e][1]) * f) * g.size;
                double u, v;
                if (!tag_to_image(s, g, a, b, u, v)) {
                    behind = true;
                    break;
                }
                if (i > 0)
                    mark_segment(ss, W, H, pu, pv, u, v);
                pu = u;
                pv = v;
                bb[0] = std::min(bb[0], u);
                bb[1] = std::min(bb[1], v);
                bb[2] = std::max(bb[2], u);
                bb[3] = std::max(bb[3], v);
            }
        }
        if (behind) {
            std::fill(ss.begin(), ss.end(), 1);  // crosses the camera plane: sample all
        } else {
            // The outline's box (straight sides without distortion, finely
            // followed with it, sheared by the rolling shutter: still straight),
            // padded by a pixel.
            g.bb[0] = bb[0] - 1;
            g.bb[1] = bb[1] - 1;
            g.bb[2] = bb[2] + 1;
            g.bb[3] = bb[3] + 1;
        }
    }
    for (const auto* polys : {&s.clutter, &s.occluders})
        for (const Polygon& p : *polys)
            for (std::size_t i = 0; i < p.points.size(); ++i) {
                const auto& a = p.points[i];
                const auto& b = p.points[(i + 1) % p.points.size()];
                mark_segment(ss, W, H, a[0], a[1], b[0], b[1]);
            }

    Sampler sampler(s, tags, bg);
    // Labels at the pixel corners: corner (i, j) is at (i - 0.5, j - 0.5).
    std::vector<int64_t> lab(static_cast<std::size_t>(W + 1) * (H + 1));
    for (int j = 0; j <= H; ++j)
        for (int i = 0; i <= W; ++i) {
            double gray;
            lab[static_cast<std::size_t>(j) * (W + 1) + i] =
                sampler.sample(i - 0.5, j - 0.5, std::min(i, W - 1), std::min(j, H - 1), gray);
        }

    cv::Mat img(H, W, CV_32F);
    const int S = s.supersample;
    for (int y = 0; y < H; ++y) {
        float* row = img.ptr<float>(y);
        for (int x = 0; x < W; ++x) {
            const std::size_t c = static_cast<std::size_t>(y) * (W + 1) + x;
            const int64_t l = lab[c];
            const bool uniform = !ss[static_cast<std::size_t>(y) * W + x] && lab[c + 1] == l &&
                                 lab[c + W + 1] == l && lab[c + W + 2] == l;
            double gray;
            if (uniform) {
                sampler.sample(x, y, x, y, gray);
                row[x] = static_cast<float>(gray);
                continue;
            }
            double sum = 0;
            for (int sy = 0; sy < S; ++sy)
                for (int sx = 0; sx < S; ++sx) {
                    const double u = x - 0.5 + (sx + 0.5) / S;
                    const double v = y - 0.5 + (sy + 0.5) / S;
                    sampler.sample(u, v, x, y, gray);
                    sum += gray;
                }
            row[x] = static_cast<float>(sum / (S * S));
        }
    }

    // Effects.
    for (const Polygon& p : s.shadows) {
        // Coverage of each pixel by the shadow: 4 x 4 samples near its outline.
        std::vector<uint8_t> near(static_cast<std::size_t>(W) * H, 0);
        double x0 = W, y0 = H, x1 = 0, y1 = 0;
        for (std::size_t i = 0; i < p.points.size(); ++i) {
            const auto& a = p.points[i];
            const auto& b = p.points[(i + 1) % p.points.size()];
            mark_segment(near, W, H, a[0], a[1], b[0], b[1]);
            x0 = std::min(x0, a[0]);
            y0 = std::min(y0, a[1]);
            x1 = std::max(x1, a[0]);
            y1 = std::max(y1, a[1]);
        }
        const int ya = std::max(0, static_cast<int>(std::floor(y0))),
                  yb = std::min(H - 1, static_cast<int>(std::ceil(y1)));
        const int xa = std::max(0, static_cast<int>(std::floor(x0))),
                  xb = std::min(W - 1, static_cast<int>(std::ceil(x1)));
        for (int y = ya; y <= yb; ++y) {
            float* row = img.ptr<float>(y);
            for (int x = xa; x <= xb; ++x) {
                double cover;
                if (near[static_cast<std::size_t>(y) * W + x]) {
                    int in = 0;
                    for (int sy = 0; sy < 4; ++sy)
                        for (int sx = 0; sx < 4; ++sx)
                            in += inside_polygon(p, x - 0.5 + (sx + 0.5) / 4,
                                                 y - 0.5 + (sy + 0.5) / 4);
                    cover = in / 16.0;
                } else {
                    cover = inside_polygon(p, x, y) ? 1 : 0;
                }
                row[x] = static_cast<float>(row[x] * (1 - cover * (1 - p.gray)));
            }
        }
    }
    if (s.illum_gx != 0 || s.illum_gy != 0 || s.vignette != 0) {
        const double r2max = (W * W + H * H) / 4.0;
        for (int y = 0; y < H; ++y) {
            float* row = img.ptr<float>(y);
            for (int x = 0; x < W; ++x) {
                const double du = x + 0.5 - W / 2.0, dv = y + 0.5 - H / 2.0;
                const double gain = (1 + s.illum_gx * du / W + s.illum_gy * dv / H) *
                                    (1 - s.vignette * (du * du + dv * dv) / r2max);
                row[x] = static_cast<float>(row[x] * std::max(0.0, gain));
            }
        }
    }
    if (s.motion_px > 0) {
        // A line kernel of the given length, built by splatting many points
        // bilinearly so fractional lengths and angles are honoured.
        const double th = s.motion_deg * kPi / 180.0;
        const int half = static_cast<int>(std::ceil(s.motion_px / 2)) + 1;
        cv::Mat k = cv::Mat::zeros(2 * half + 1, 2 * half + 1, CV_32F);
        const int n = std::max(16, static_cast<int>(s.motion_px * 16));
        for (int i = 0; i < n; ++i) {
            const double f = (i + 0.5) / n - 0.5;
            const double px = half + f * s.motion_px * std::cos(th);
            const double py = half + f * s.motion_px * std::sin(th);
            const int x0 = static_cast<int>(std::floor(px)), y0 = static_cast<int>(std::floor(py));
            const double fx = px - x0, fy = py - y0;
            k.at<float>(y0, x0) += static_cast<float>((1 - fx) * (1 - fy));
            k.at<float>(y0, x0 + 1) += static_cast<float>(fx * (1 - fy));
            k.at<float>(y0 + 1, x0) += static_cast<float>((1 - fx) * fy);
            k.at<float>(y0 + 1, x0 + 1) += static_cast<float>(fx * fy);
        }
        k /= cv::sum(k)[0];
        cv::filter2D(img, img, -1, k, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    }
    if (s.blur_sigma > 0)
        cv::GaussianBlur(img, img, cv::Size(0, 0), s.blur_sigma, s.blur_sigma,
                         cv::BORDER_REPLICATE);
    if (s.noise_sigma > 0 && s.shot_noise == 0) {
        std::mt19937 rng(s.seed);
        std::normal_distribution<double> nd(0.0, s.noise_sigma);
        for (int y = 0; y < H; ++y) {
            float* row = img.ptr<float>(y);
            for (int x = 0; x < W; ++x)
                row[x] = static_cast<float>(row[x] + nd(rng));
        }
    } else if (s.shot_noise > 0) {
        std::mt19937 rng(s.seed);
        std::normal_distribution<double> nd(0.0, 1.0);
        const double read2 = s.noise_sigma * s.noise_sigma;
        for (int y = 0; y < H; ++y) {
            float* row = img.ptr<float>(y);
            for (int x = 0; x < W; ++x) {
                const double sd = std::sqrt(read2 + s.shot_noise * std::max(0.0f, row[x]));
                row[x] = static_cast<float>(row[x] + sd * nd(rng));
            }
        }
    }

    Rendered out;
    out.image.resize(W, H);
    for (int y = 0; y < H; ++y) {
        const float* src = img.ptr<float>(y);
        uint8_t* dst = out.image.view().row(y);
        for (int x = 0; x < W; ++x)
            dst[x] = static_cast<uint8_t>(std::clamp(std::lround(src[x]), 0L, 255L));
    }
    if (s.jpeg_quality > 0) {
        cv::Mat m(H, W, CV_8U, out.image.data(), static_cast<std::size_t>(out.image.stride()));
        std::vector<uint8_t> buf;
        cv::imencode(".jpg", m, buf, {cv::IMWRITE_JPEG_QUALITY, s.jpeg_quality});
        const cv::Mat back = cv::imdecode(buf, cv::IMREAD_GRAYSCALE);
        if (back.rows != H || back.cols != W)
            throw IoError("render: JPEG round trip failed");
        for (int y = 0; y < H; ++y)
            std::copy_n(back.ptr<uint8_t>(y), W, out.image.view().row(y));
    }

    // Ground truth.
    for (std::size_t k = 0; k < tags.size(); ++k) {
        const TagGeom& g = tags[k];
        const TagSpec& spec = s.tags[k];
        TagTruth t;
        t.family = spec.family;
        t.id = spec.id;
        t.size = spec.size;
        t.pose = spec.pose;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                t.camera_pose.R[3 * r + c] = g.R[3 * c + r];
        for (int r = 0; r < 3; ++r)
            t.camera_pose.t[r] = -(g.R[r] * g.t[0] + g.R[3 + r] * g.t[1] + g.R[6 + r] * g.t[2]);
        const double h = g.size / 2;
        const double cs[4][2] = {{-h, h}, {h, h}, {h, -h}, {-h, -h}};
        bool ok = true;
        for (int i = 0; i < 4; ++i) {
            double u = 0, v = 0;
            ok = tag_to_image(s, g, cs[i][0], cs[i][1], u, v) && ok;
            t.corners_opencv[i] = {u, v};
            t.corners[i] = {u + kApriltagPixelOffset, v + kApriltagPixelOffset};
        }
        {
            double u = 0, v = 0;
            ok = tag_to_image(s, g, 0, 0, u, v) && ok;
            t.center = {u + kApriltagPixelOffset, v + kApriltagPixelOffset};
        }
        // Extent of the whole tag in the image.
        Polygon ext;
        const double lo = (-g.border_start - g.margin) / g.wab - 0.5;
        const double hi = (g.tw - g.border_start + g.margin) / g.wab - 0.5;
        const double ca[4][2] = {{lo, lo}, {hi, lo}, {hi, hi}, {lo, hi}};
        bool inside = ok;
        for (auto& c : ca) {
            double u = 0, v = 0;
            inside = tag_to_image(s, g, c[0] * g.size, c[1] * g.size, u, v) && inside;
            inside = inside && u >= -0.5 && u <= W - 0.5 && v >= -0.5 && v <= H - 0.5;
            ext.points.push_back({u, v});
        }
        t.in_image = inside;
        for (const Polygon& p : s.occluders)
            t.occluded = t.occluded || polygons_overlap(p, ext);
        t.facing = (g.R[2] * g.t[0] + g.R[5] * g.t[1] + g.R[8] * g.t[2]) > 0;
        out.truth.push_back(t);
    }
    return out;
}

int add_random_tags(Scene& s, const std::string& fam, int n, double min_px, double max_px,
                    double max_tilt_deg, uint32_t seed, const std::vector<int>& ids,
                    double margin) {
    const FamilyInfo fi = family_info(fam);
    if (!(min_px > 0 && max_px >= min_px) || n < 0 || !(max_tilt_deg >= 0 && max_tilt_deg < 90))
        throw InvalidArgument("render: random tags need 0 < min_px <= max_px, n >= 0, tilt < 90");
    const CameraModel& cam = s.camera;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(0, 1);
    std::vector<int> pool = ids;
    if (pool.empty())
        for (int i = 0; i < fi.ncodes; ++i)
            pool.push_back(i);
    std::shuffle(pool.begin(), pool.end(), rng);
    // Discs already taken (centre, radius), the scene's own tags included.
    std::vector<std::array<double, 3>> taken;
    for (const TagSpec& t : s.tags) {
        const TagGeom g = make_geom(t);
        double u, v, u2, v2;
        if (tag_to_image(s, g, 0, 0, u, v) && tag_to_image(s, g, t.size, t.size, u2, v2))
            taken.push_back({u, v, std::hypot(u2 - u, v2 - v) * 1.2});
    }
    const double ext = (fi.total_width / 2.0 + margin) / fi.width_at_border;  // half extent / size
    int placed = 0;
    for (int attempt = 0; placed < n && attempt < 400 * n; ++attempt) {
        TagSpec t;
        t.family = fam;
        t.id = pool[static_cast<std::size_t>(placed) % pool.size()];
        t.size = 0.1;
        t.margin = margin;
        const double side = min_px * std::pow(max_px / min_px, U(rng));
        const double z = cam.fy * t.size / side;
        const double tilt = U(rng) * max_tilt_deg * kPi / 180, axis = U(rng) * 2 * kPi;
        const std::array<double, 9> A = rotation_from_rvec(tilt * std::cos(axis),
                                                           tilt * std::sin(axis), 0),
                                    B = rotation_from_rvec(0, 0, U(rng) * 2 * kPi);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) {
                double acc = 0;
                for (int k = 0; k < 3; ++k)
                    acc += A[3 * i + k] * B[3 * k + j];
                t.pose.R[3 * i + j] = acc;
            }
        const double r = side * ext * std::sqrt(2.0) + 2;  // disc around the extent
        const double u = r + U(rng) * (cam.width - 2 * r), v = r + U(rng) * (cam.height - 2 * r);
        if (u < r || v < r)
            continue;  // the frame is too small for this tag
        double x, y;
        if (!cam.unproject(u, v, x, y))
            continue;
        t.pose.t = {x * z, y * z, z};
        // Inside the image, whole extent (with the rolling shutter), and apart.
        const TagGeom g = make_geom(t);
        bool ok = true;
        double cu = 0, cv = 0, rad = 0;
        ok = tag_to_image(s, g, 0, 0, cu, cv);
        for (int c = 0; c < 4 && ok; ++c) {
            double pu, pv;
            ok = tag_to_image(s, g, (c % 3 ? ext : -ext) * t.size, (c < 2 ? ext : -ext) * t.size,
                              pu, pv) &&
                 pu >= 1 && pv >= 1 && pu <= cam.width - 2 && pv <= cam.height - 2;
            rad = std::max(rad, std::hypot(pu - cu, pv - cv));
        }
        for (const auto& d : taken)
            ok = ok && std::hypot(d[0] - cu, d[1] - cv) > d[2] + rad + 2;
        if (!ok)
            continue;
        taken.push_back({cu, cv, rad});
        s.tags.push_back(t);
        ++placed;
    }
    return placed;
}

void add_clutter(Scene& s, int n, uint32_t seed) {
    const int W = s.camera.width, H = s.camera.height;
    std::mt19937 rng(seed + 7919u);
    std::uniform_real_distribution<double> ux(0, W), uy(0, H), us(8, 0.25 * std::min(W, H)),
        ua(0, kPi), ug(0, 255);
    for (int k = 0; k < n; ++k) {
        const double cx = ux(rng), cy = uy(rng), side = us(rng), th = ua(rng);
        Polygon p;
        for (int j = 0; j < 4; ++j) {
            const double ang = th + j * kPi / 2;
            p.points.push_back({cx + side / std::sqrt(2.0) * std::cos(ang),
                                cy + side / std::sqrt(2.0) * std::sin(ang)});
        }
        p.gray = ug(rng);
        s.clutter.push_back(p);
    }
}

void add_side_occluders(Scene& s, int per_tag, double gray, uint32_t seed, double width_cells) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(0, 1);
    for (const TagSpec& t : s.tags) {
        const TagGeom g = make_geom(t);
        const double w = g.wab;
        if (w < 3 + width_cells)
            continue;
        for (int k = 0; k < per_tag; ++k) {
            // Border-relative cells: the border square is [0, w] x [0, w].
            const int side = static_cast<int>(U(rng) * 4) % 4;
            const double a0 = 1.5 + U(rng) * (w - 3 - width_cells), a1 = a0 + width_cells;
            // Across the side: from one cell outside to the inner edge of the border cell.
            const double q[4][2] = {{a0, -1}, {a1, -1}, {a1, 1}, {a0, 1}};
            Polygon p;
            p.gray = gray;
            bool ok = true;
            for (const auto& c : q) {
                double cx = c[0], cy = c[1];  // side 0: the top; others by turning
                if (side == 1)
                    cx = w - c[1], cy = c[0];
                else if (side == 2)
                    cx = w - c[0], cy = w - c[1];
                else if (side == 3)
                    cx = c[1], cy = w - c[0];
                double u, v;
                ok = ok &&
                     tag_to_image(s, g, (cx / w - 0.5) * g.size, (cy / w - 0.5) * g.size, u, v);
                p.points.push_back({u, v});
            }
            if (ok)
                s.occluders.push_back(p);
        }
    }
}

void write_image(const std::string& path, const Image<uint8_t>& image) {
    cv::Mat m(image.height(), image.width(), CV_8U, const_cast<uint8_t*>(image.data()),
              static_cast<std::size_t>(image.stride()));
    bool ok = false;
    try {
        ok = cv::imwrite(path, m);
    } catch (const cv::Exception& e) {
        throw IoError(path + ": cannot write image: " + e.what());
    }
    if (!ok)
        throw IoError(path + ": cannot write image");
}

}  // namespace zt::render
