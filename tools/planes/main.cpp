// zynqtag-planes: runs the pixel front (blur, gradient magnitude, theta) on
// images and writes each plane as a picture, plus statistics. With --raw it also
// writes the planes as raw little-endian files, byte for byte what the driver's
// CAPTURE buffers hold, for comparison with the device.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/error.hpp>

#include "cli.hpp"
#include "media.hpp"

namespace {

struct Stats {
    double min = 1e300, max = -1e300, mean = 0;
};

template <class T>
Stats stats(const zt::PlaneView<T>& p) {
    Stats s;
    double sum = 0;
    for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) {
            const double v = p.at(x, y);
            s.min = std::fmin(s.min, v);
            s.max = std::fmax(s.max, v);
            sum += v;
        }
    s.mean = sum / (double(p.width) * p.height);
    return s;
}

void write_png(const std::string& path, const cv::Mat& m) {
    if (!cv::imwrite(path, m))
        throw zt::IoError(path + ": cannot write the picture");
}

// Full-saturation HSV to BGR in integers (hue 0..179 as OpenCV's 8-bit HSV,
// value 0..255), so the theta picture is the same on every machine: OpenCV's
// cvtColor converts through floats with SIMD code of its own per CPU, and its
// pictures differ in the last bit between the host and the board.
cv::Vec3b hue_to_bgr(unsigned hue, unsigned v) {
    const unsigned sector = hue / 30 % 6, up = (v * (hue % 30) + 15) / 30, down = v - up;
    const auto c = [](unsigned x) { return static_cast<uchar>(x); };
    switch (sector) {
        case 0:
            return {0, c(up), c(v)};
        case 1:
            return {0, c(v), c(down)};
        case 2:
            return {c(up), c(v), 0};
        case 3:
            return {c(v), c(down), 0};
        case 4:
            return {c(v), 0, c(up)};
        default:
            return {c(down), 0, c(v)};
    }
}

template <class T>
void write_raw(const std::string& path, const zt::PlaneView<T>& p) {
    std::ofstream f(path, std::ios::binary);
    for (int y = 0; y < p.height && f; ++y)
        f.write(reinterpret_cast<const char*>(p.row(y)),
                static_cast<std::streamsize>(sizeof(T)) * p.width);
    if (!f)
        throw zt::IoError(path + ": cannot write: " + std::strerror(errno));
}

cv::Mat load(const std::string& path, const std::string& gray_raw) {
    if (gray_raw.empty())
        return zt::tools::read_gray_picture(path);
    const std::string fmt = zt::tools::picture_format(path);
    if (!fmt.empty())
        throw zt::IoError(path + ": is a " + fmt +
                          " picture, not raw gray (drop --gray-raw to read it as a picture)");
    int w = 0, h = 0;
    zt::parse_frame_size(gray_raw, w, h);
    std::ifstream f(path, std::ios::binary | std::ios::ate);
    if (!f)
        throw zt::IoError(path + ": cannot open: " + std::strerror(errno), errno);
    const std::streamoff size = f.tellg();
    const std::streamoff want = static_cast<std::streamoff>(w) * h;
    if (size != want)
        throw zt::IoError(path + ": " + std::to_string(size) + " bytes, but " + gray_raw +
                          " gray is " + std::to_string(want));
    f.seekg(0);
    const zt::Image<uint8_t> img = zt::read_gray_raw(f, gray_raw, path);
    cv::Mat m(h, w, CV_8U);
    for (int y = 0; y < h; ++y)
        std::memcpy(m.ptr(y), img.view().row(y), static_cast<std::size_t>(w));
    return m;
}

std::string stem(const std::string& path) {
    std::string s = path.substr(path.find_last_of('/') + 1);
    const auto dot = s.find_last_of('.');
    return dot == std::string::npos ? s : s.substr(0, dot);
}

void run(const std::string& path, const std::string& out, double sigma, bool reference, bool raw,
         const std::string& gray_raw) {
    const cv::Mat img = load(path, gray_raw);
    zt::PlaneSet planes;
    planes.resize(img.cols, img.rows);
    const zt::GrayView in{img.data, img.cols, img.rows, static_cast<std::ptrdiff_t>(img.step)};
    const zt_blur_coefs k = zt::blur_coefs_for_sigma(sigma);
    if (reference)
        zt::planes_reference(in, k, planes.out());
    else
        zt::CpuPlanes().compute(in, k, planes.out());

    const std::string base = out + "/" + stem(path);
    const auto b = planes.blur.view();
    const auto m = planes.mag.view();
    const auto t = planes.theta.view();
    cv::Mat blur(b.height, b.width, CV_8U, b.data, static_cast<std::size_t>(b.stride));
    cv::Mat mag16(m.height, m.width, CV_16U, m.data, static_cast<std::size_t>(m.stride));
    cv::Mat theta16(t.height, t.width, CV_16U, t.data, static_cast<std::size_t>(t.stride));
    write_png(base + "-blur.png", blur);
    // Magnitude for the eye: gray levels per two pixels (Q9.4 / 16), saturated at 255.
    cv::Mat mag8;
    mag16.convertTo(mag8, CV_8U, 1.0 / 16.0);
    write_png(base + "-magnitude.png", mag8);
    // Theta for the eye: hue = direction, brightness = magnitude.
    cv::Mat bgr(t.height, t.width, CV_8UC3);
    for (int y = 0; y < t.height; ++y)
        for (int x = 0; x < t.width; ++x)
            bgr.at<cv::Vec3b>(y, x) = hue_to_bgr(t.at(x, y) * 180u >> 16, mag8.at<uchar>(y, x));
    write_png(base + "-theta.png", bgr);
    if (raw) {
        write_raw(base + ".blur.raw", b);
        write_raw(base + ".mag.raw", m);
        write_raw(base + ".theta.raw", t);
    }

    const Stats sb = stats(b), sm = stats(m);
    long strong = 0;
    double dir[4] = {0, 0, 0, 0};  // strong pixels per quadrant of theta
    for (int y = 0; y < m.height; ++y)
        for (int x = 0; x < m.width; ++x)
            if (m.at(x, y) >= 16 * 16) {  // >= 16 gray levels across two pixels
                ++strong;
                dir[t.at(x, y) >> 14] += 1;
            }
    std::printf("%s: %dx%d, sigma %s (coefficients %u %u %u %u /1024), %s backend\n", path.c_str(),
                img.cols, img.rows, zt::tools::format_number(sigma).c_str(), k.c[0], k.c[1], k.c[2],
                k.c[3], reference ? "reference" : "optimized CPU");
    std::printf("  blurred    min %3.0f  max %3.0f  mean %7.2f\n", sb.min, sb.max, sb.mean);
    std::printf(
        "  magnitude  min %3.0f  max %4.0f  mean %7.2f  (Q9.4: /16 = gray levels per 2 px)\n",
        sm.min, sm.max, sm.mean);
    std::printf(
        "  theta      %ld strong-edge pixels (>= 16 gray levels): %.1f%% right, %.1f%% down, "
        "%.1f%% left, %.1f%% up\n",
        strong, strong ? 100 * dir[0] / strong : 0, strong ? 100 * dir[1] / strong : 0,
        strong ? 100 * dir[2] / strong : 0, strong ? 100 * dir[3] / strong : 0);
    std::printf("  wrote %s-{blur,magnitude,theta}.png%s\n", base.c_str(),
                raw ? " and .{blur,mag,theta}.raw" : "");
}

}  // namespace

int main(int argc, char** argv) {
    zt::tools::quiet_opencv();
    auto app = zt::tools::make_app(
        "zynqtag-planes",
        "Runs the pixel front (blur, gradient magnitude, theta) on images and writes each\n"
        "plane as a picture, NAME-{blur,magnitude,theta}.png, with statistics on stdout.");
    std::string out = ".", gray_raw, impl = "optimized";
    double sigma = 0.8;
    bool raw = false;
    std::vector<std::string> images;
    app->add_option("IMAGE", images, "pictures (PNG, JPEG, PGM...; anything OpenCV reads)")
        ->required();
    app->add_option("--out", out, "directory for the pictures (created when missing)")
        ->type_name("DIR");
    app->add_option("--sigma", sigma, "blur sigma in pixels")
        ->type_name("S")
        ->check(zt::tools::range(0, 2));
    app->add_option("--impl", impl, "CPU implementation")
        ->type_name("NAME")
        ->check(zt::tools::one_of({"optimized", "reference"}));
    app->add_flag("--raw", raw,
                  "also write NAME.{blur,mag,theta}.raw (u8 / u16 little endian, lines packed "
                  "without padding), byte for byte the driver's CAPTURE buffers");
    app->add_option("--gray-raw", gray_raw,
                    "read each IMAGE as raw 8-bit gray of that size instead of a picture")
        ->type_name("WxH")
        ->check(zt::tools::frame_size());
    return zt::tools::run(*app, argc, argv, [&] {
        zt::tools::make_dirs(out);
        int failed = 0;
        for (const auto& path : images) {
            try {
                run(path, out, sigma, impl == "reference", raw, gray_raw);
            } catch (const std::exception& e) {
                std::fprintf(stderr, "zynqtag-planes: %s\n", e.what());
                ++failed;
            }
        }
        return failed ? 1 : 0;
    });
}
