#include "image_sets.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "zynqtag/error.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#ifndef ZT_REAL_DIR
#define ZT_REAL_DIR "../shared/real"
#endif
#ifndef ZT_NEGATIVES_DIR
#define ZT_NEGATIVES_DIR "negatives"
#endif

namespace zt::sets {
namespace fs = std::filesystem;
namespace {

Image<uint8_t> to_image(const cv::Mat& m) {
    Image<uint8_t> img(m.cols, m.rows);
    for (int y = 0; y < m.rows; ++y)
        std::copy_n(m.ptr<uint8_t>(y), m.cols, img.view().row(y));
    return img;
}

Image<uint8_t> read_gray(const std::string& path) {
    const cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (m.empty())
        throw IoError(path + ": cannot read image");
    return to_image(m);
}

bool is_image(const fs::path& p) {
    std::string e = p.extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
    return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".pgm" || e == ".bmp" ||
           e == ".tif" || e == ".tiff";
}

// Files of dir whose names start with prefix and are images, sorted.
std::vector<std::string> files(const std::string& dir, const std::string& prefix) {
    std::vector<std::string> out;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string n = e.path().filename().string();
        if (n.rfind(prefix, 0) == 0 && is_image(e.path()))
            out.push_back(e.path().string());
    }
    if (ec)
        throw IoError(dir + ": cannot list: " + ec.message());
    std::sort(out.begin(), out.end());
    if (out.empty())
        throw IoError(dir + ": no image named " + prefix + "*");
    return out;
}

std::vector<std::pair<int, int>> parse_ids(const std::string& ids) {
    std::vector<std::pair<int, int>> v;
    std::size_t pos = 0;
    while (pos < ids.size()) {
        std::size_t end = ids.find(',', pos);
        if (end == std::string::npos)
            end = ids.size();
        const std::string item = ids.substr(pos, end - pos);
        int a = 0, b = 0;
        char tail = 0;
        const int n = std::sscanf(item.c_str(), "%d-%d%c", &a, &b, &tail);
        if (n == 1 && item.find('-') == std::string::npos)
            b = a;
        else if (n != 2)
            throw InvalidArgument("ids '" + ids + "': expected a list such as 1-16 or 0-6,24-30");
        if (a < 0 || b < a)
            throw InvalidArgument("ids '" + ids + "': bad range '" + item + "'");
        v.emplace_back(a, b);
        pos = end + 1;
    }
    return v;
}

ImageSet real(const std::string& name, const std::string& family, const std::string& what,
              const std::string& ids, std::vector<std::string> paths) {
    ImageSet s;
    s.name = name;
    s.family = family;
    s.what = what;
    if (family == "tag16h5")
        s.max_hamming = 0;
    if (ids != "*") {
        s.any_id = false;
        if (ids != "none")
            s.valid = parse_ids(ids);
    }
    for (const std::string& p : paths)
        s.frames.push_back({fs::path(p).filename().string(), read_gray(p), {}});
    return s;
}

// The common scene of the rendered sets: a camera, a mid-gray background with
// high-contrast clutter under the tags.
render::Scene base(int W, int H, uint32_t seed) {
    render::Scene s;
    s.camera = CameraModel::from_vertical_fov(W, H, 45);
    s.supersample = 4;
    s.seed = seed;
    s.background = 120;
    render::add_clutter(s, W * H / 12000, seed);
    return s;
}

render::Scene scene_for(const std::string& name, int frame) {
    const uint32_t seed = 1000u * static_cast<uint32_t>(name.size()) + 17u * frame + 1u;
    const std::string fam = "tag36h11";
    if (name == "render-small-jpeg") {
        render::Scene s = base(1280, 720, seed);
        render::add_random_tags(s, fam, 45, 10, 40, 45, seed);
        s.blur_sigma = 0.6;
        s.vignette = 0.25;
        s.noise_sigma = 1.5;
        s.shot_noise = 0.15;
        s.jpeg_quality = 70;
        return s;
    }
    if (name == "render-blur") {
        render::Scene s = base(1280, 720, seed);
        render::add_random_tags(s, fam, 25, 30, 120, 45, seed);
        if (frame == 0) {
            s.blur_sigma = 2.0;
        } else {
            s.blur_sigma = 0.5;
            s.motion_px = 8;
            s.motion_deg = 30;
        }
        s.illum_gx = 0.4;
        s.illum_gy = -0.3;
        s.noise_sigma = 1.5;
        s.jpeg_quality = 85;
        return s;
    }
    if (name == "render-contrast") {
        render::Scene s = base(1280, 720, seed);
        render::add_random_tags(s, fam, 25, 20, 100, 45, seed);
        s.black = 105;
        s.white = 135;
        // Diagonal bands of shadow across the frame.
        for (int k = 0; k < 3; ++k) {
            const double x = 150 + 400 * k + 100 * frame;
            s.shadows.push_back({{{x, -10}, {x + 180, -10}, {x - 120, 730}, {x - 300, 730}}, 0.45});
        }
        s.vignette = 0.4;
        s.noise_sigma = 1.0;
        s.shot_noise = 0.1;
        s.jpeg_quality = 85;
        return s;
    }
    if (name == "render-occluded") {
        render::Scene s = base(1280, 720, seed);
        render::add_random_tags(s, fam, 20, 40, 160, 40, seed);
        render::add_side_occluders(s, 2, frame == 0 ? 255 : 40, seed);
        s.blur_sigma = 0.6;
        s.noise_sigma = 1.5;
        s.jpeg_quality = 85;
        return s;
    }
    if (name == "render-large") {
        render::Scene s = base(1280, 720, seed);
        s.camera.dist.k1 = -0.25;
        s.camera.dist.k2 = 0.08;
        render::add_random_tags(s, fam, 4, 180, 450, 35, seed);
        s.blur_sigma = 0.8;
        s.noise_sigma = 1.5;
        s.jpeg_quality = 85;
        return s;
    }
    if (name == "render-hd") {
        render::Scene s = base(1920, 1080, seed);
        s.rolling_px = 12;
        render::add_random_tags(s, fam, 60, 15, 80, 45, seed);
        s.blur_sigma = 0.7;
        s.noise_sigma = 1.5;
        s.shot_noise = 0.1;
        s.jpeg_quality = 80;
        return s;
    }
    throw InvalidArgument("unknown image set '" + name + "' (see zynqtag-bench real --help)");
}

const char* rendered_what(const std::string& name) {
    if (name == "render-small-jpeg")
        return "1280x720, 45 tag36h11 tags 10-40 px, JPEG q70, noise, vignette";
    if (name == "render-blur")
        return "1280x720, 25 tags 30-120 px, defocus sigma 2 / motion 8 px, lighting gradient";
    if (name == "render-contrast")
        return "1280x720, 25 tags 20-100 px, 30 gray levels, shadow bands, vignette, noise";
    if (name == "render-occluded")
        return "1280x720, 20 tags 40-160 px, 2 bars across sides per tag (glare / dark)";
    if (name == "render-large")
        return "1280x720, 4 tags 180-450 px, barrel distortion (k1 -0.25)";
    return "1920x1080, 60 tags 15-80 px, rolling shutter 12 px, JPEG q80, noise";
}

}  // namespace

bool ImageSet::valid_id(int id) const {
    if (any_id)
        return true;
    for (const auto& [a, b] : valid)
        if (id >= a && id <= b)
            return true;
    return false;
}

std::string default_real_dir() {
    return ZT_REAL_DIR;
}

std::vector<std::string> real_set_names() {
    return {"2024", "2023", "tag16h5-1280", "tag36h11-640", "robots", "corner", "stress"};
}

std::vector<std::string> rendered_set_names() {
    return {"render-small-jpeg", "render-blur",  "render-contrast",
            "render-occluded",   "render-large", "render-hd"};
}

ImageSet load_set(const std::string& name, const std::string& dir) {
    const std::string d = dir + "/";
    if (name == "2024")
        return real(name, "tag36h11", "FRC 2024 field photos, LifeCam 1280x720 JPEG", "1-16",
                    files(dir, "2024_"));
    if (name == "2023")
        return real(name, "tag16h5", "FRC 2023 field photos, LifeCam 1280x720 PNG", "1-8",
                    files(dir, "2023_AprilTags_"));
    if (name == "tag16h5-1280")
        return real(name, "tag16h5", "one tag16h5 photo, 1280x720", "0-29",
                    {d + "apriltag_tag1_16h5_1280.png"});
    if (name == "tag36h11-640")
        return real(name, "tag36h11", "one tag36h11 photo, 640x480 JPEG", "*",
                    {d + "apriltag_tag1_640_480.jpg"});
    if (name == "robots")
        return real(name, "tag36h11", "robot photo, 316x160 JPEG, small tags", "*",
                    {d + "apriltag_robots.jpg"});
    if (name == "corner")
        return real(name, "tag36h11", "a tag cut by the image corner (nothing decodable)", "none",
                    {d + "apriltag_tag_corner_1280.jpg"});
    if (name == "stress")
        return real(name, "tag36h11", "dense board, 280 tags, 3256x1228",
                    "0-6,24-30,48-54,72-78,96-102", {d + "apriltag_36h11_stress_test.png"});
    ImageSet s;
    s.name = name;
    s.family = "tag36h11";
    s.rendered = true;
    s.what = rendered_what(name);
    for (int f = 0; f < 2; ++f) {
        const render::Scene sc = scene_for(name, f);
        render::Rendered r = render::render(sc);
        s.frames.push_back(
            {name + "#" + std::to_string(f), std::move(r.image), std::move(r.truth)});
    }
    return s;
}

ImageSet load_files(const std::string& path, const std::string& family, const std::string& ids) {
    std::vector<std::string> paths;
    if (!fs::exists(path))
        throw InvalidArgument("'" + path + "' is neither an image set nor a file or folder");
    if (fs::is_directory(path)) {
        for (const auto& e : fs::directory_iterator(path))
            if (is_image(e.path()))
                paths.push_back(e.path().string());
        std::sort(paths.begin(), paths.end());
        if (paths.empty())
            throw IoError(path + ": no image files (png, jpg, pgm, bmp, tif)");
    } else {
        paths.push_back(path);
    }
    return real(path, family, "files", ids.empty() ? "*" : ids, paths);
}

std::string default_negatives_dir() {
    return ZT_NEGATIVES_DIR;
}

ImageSet load_negatives(const std::string& dir) {
    ImageSet s;
    s.name = "negatives";
    s.family = "";
    s.any_id = false;  // every detection is false
    std::vector<std::string> paths;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
        if (is_image(e.path()))
            paths.push_back(e.path().string());
    if (ec || paths.empty())
        throw IoError(dir + ": no negative images (run tests/detect/fetch_negatives.sh " + dir +
                      ")");
    std::sort(paths.begin(), paths.end());
    for (const std::string& p : paths) {
        cv::Mat m = cv::imread(p, cv::IMREAD_GRAYSCALE);
        if (m.empty())
            throw IoError(p + ": cannot read image");
        const int big = std::max(m.cols, m.rows);
        if (big > 2048)
            cv::resize(m, m, cv::Size(), 2048.0 / big, 2048.0 / big, cv::INTER_AREA);
        const std::string n = fs::path(p).filename().string();
        s.frames.push_back({n, to_image(m), {}});
        cv::Mat t;
        cv::rotate(m, t, cv::ROTATE_90_CLOCKWISE);
        s.frames.push_back({n + " turned", to_image(t), {}});
        t = 255 - m;
        s.frames.push_back({n + " inverted", to_image(t), {}});
        if (std::min(m.cols, m.rows) >= 64) {
            cv::resize(m, t, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
            s.frames.push_back({n + " half", to_image(t), {}});
        }
    }
    s.what = std::to_string(paths.size()) + " photos and textures from Debian packages, " +
             std::to_string(s.frames.size()) + " frames with the variants";
    return s;
}

Tag tag_of(int id, const double (*c)[2], const double* center) {
    Tag t;
    t.id = id;
    t.center[0] = center[0];
    t.center[1] = center[1];
    for (int k = 0; k < 4; ++k)
        t.side += std::hypot(c[k][0] - c[(k + 1) % 4][0], c[k][1] - c[(k + 1) % 4][1]) / 4;
    return t;
}

bool same_tag(const Tag& a, const Tag& b) {
    const double r = std::max(3.0, 0.25 * std::max(a.side, b.side));
    return a.id == b.id && std::hypot(a.center[0] - b.center[0], a.center[1] - b.center[1]) < r;
}

bool contains(const std::vector<Tag>& v, const Tag& t) {
    return std::any_of(v.begin(), v.end(), [&](const Tag& x) { return same_tag(x, t); });
}

bool is_true(const ImageSet& set, const Frame& f, const Tag& t) {
    if (!set.valid_id(t.id) || t.hamming > set.max_hamming)
        return false;
    if (!set.rendered)
        return true;
    for (const render::TagTruth& tr : f.truth) {
        double c[4][2];
        for (int k = 0; k < 4; ++k)
            c[k][0] = tr.corners[k][0], c[k][1] = tr.corners[k][1];
        if (same_tag(tag_of(tr.id, c, tr.center.data()), t))
            return true;
    }
    return false;
}

}  // namespace zt::sets
