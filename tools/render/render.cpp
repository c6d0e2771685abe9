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
};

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
        if (s_.camera.unproject(u, v, x, y)) {
            Hit best;
            std::size_t which = 0;
            for (std::size_t k = 0; k < tags_.size(); ++k) {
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
    if (s.blur_sigma < 0 || s.noise_sigma < 0 || s.motion_px < 0)
        throw InvalidArgument("render: blur, noise and motion must be >= 0");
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
    for (const TagSpec& spec : s.tags) {
        apriltag_family_t* fam = family(spec.family);
        if (spec.id < 0 || static_cast<uint32_t>(spec.id) >= fam->ncodes)
            throw InvalidArgument("render: " + spec.family + " has ids 0.." +
                                  std::to_string(fam->ncodes - 1) + ", not " +
                                  std::to_string(spec.id));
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
        tags.push_back(std::move(g));
    }

    cv::Mat bg;
    if (!s.background_image.empty()) {
        cv::Mat src = cv::imread(s.background_image, cv::IMREAD_GRAYSCALE);
        if (src.empty())
            throw IoError(s.background_image + ": cannot read background picture");
        cv::resize(src, bg, cv::Size(W, H), 0, 0, cv::INTER_AREA);
    }

    // Pixels that always get supersampled.
    std::vector<uint8_t> ss(static_cast<std::size_t>(W) * H, 0);
    for (const TagGeom& g : tags) {
        // The outline of the tag's whole extent (texture plus margin), finely
        // subdivided so distortion's curvature is followed.
        const double lo = (-g.border_start - g.margin) / g.wab - 0.5;
        const double hi = (g.tw - g.border_start + g.margin) / g.wab - 0.5;
        const double ca[4][2] = {{lo, lo}, {hi, lo}, {hi, hi}, {lo, hi}};
        const int kSub = s.camera.dist.any() ? 256 : 1;
        bool behind = false;
        for (int e = 0; e < 4 && !behind; ++e) {
            double pu = 0, pv = 0;
            for (int i = 0; i <= kSub; ++i) {
                const double f = static_cast<double>(i) / kSub;
                const double a = (ca[e][0] + (ca[(e + 1) % 4][0] - ca[e][0]) * f) * g.size;
                const double b = (ca[e][1] + (ca[(e + 1) % 4][1] - ca[e][1]) * f) * g.size;
                double X[3], u, v;
                tag_to_cam(g, a, b, X);
                if (!project_point(s.camera, X, u, v)) {
                    behind = true;
                    break;
                }
                if (i > 0)
                    mark_segment(ss, W, H, pu, pv, u, v);
                pu = u;
                pv = v;
            }
        }
        if (behind)
            std::fill(ss.begin(), ss.end(), 1);  // crosses the camera plane: sample all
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
    if (s.illum_gx != 0 || s.illum_gy != 0) {
        for (int y = 0; y < H; ++y) {
            float* row = img.ptr<float>(y);
            for (int x = 0; x < W; ++x) {
                const double gain =
                    1 + s.illum_gx * (x + 0.5 - W / 2.0) / W + s.illum_gy * (y + 0.5 - H / 2.0) / H;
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
    if (s.noise_sigma > 0) {
        std::mt19937 rng(s.seed);
        std::normal_distribution<double> nd(0.0, s.noise_sigma);
        for (int y = 0; y < H; ++y) {
            float* row = img.ptr<float>(y);
            for (int x = 0; x < W; ++x)
                row[x] = static_cast<float>(row[x] + nd(rng));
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
            double X[3], u = 0, v = 0;
            tag_to_cam(g, cs[i][0], cs[i][1], X);
            ok = project_point(s.camera, X, u, v) && ok;
            t.corners_opencv[i] = {u, v};
            t.corners[i] = {u + kApriltagPixelOffset, v + kApriltagPixelOffset};
        }
        {
            double X[3], u = 0, v = 0;
            tag_to_cam(g, 0, 0, X);
            ok = project_point(s.camera, X, u, v) && ok;
            t.center = {u + kApriltagPixelOffset, v + kApriltagPixelOffset};
        }
        // Extent of the whole tag in the image.
        Polygon ext;
        const double lo = (-g.border_start - g.margin) / g.wab - 0.5;
        const double hi = (g.tw - g.border_start + g.margin) / g.wab - 0.5;
        const double ca[4][2] = {{lo, lo}, {hi, lo}, {hi, hi}, {lo, hi}};
        bool inside = ok;
        for (auto& c : ca) {
            double X[3], u = 0, v = 0;
            tag_to_cam(g, c[0] * g.size, c[1] * g.size, X);
            inside = project_point(s.camera, X, u, v) && inside;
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
