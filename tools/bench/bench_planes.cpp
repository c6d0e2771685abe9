// zynqtag-bench planes: the pixel front on the same 640x480 frames, single
// threaded, side by side: the optimized CPU backend, the reference one, and a
// floating-point OpenCV pipeline (GaussianBlur, central differences,
// cv::magnitude, cv::phase) doing the same job.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include <zynqtag/cpu_planes.hpp>

#include "bench.hpp"

namespace {

// A frame with tag-like content: dark rotated squares, edges at every angle, noise.
cv::Mat make_frame(int w, int h, unsigned seed) {
    cv::Mat img(h, w, CV_8U, cv::Scalar(190));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    for (int i = 0; i < 40; ++i) {
        const cv::RotatedRect r(cv::Point2f(u(rng) * w, u(rng) * h),
                                cv::Size2f(10.f + 60.f * u(rng), 10.f + 60.f * u(rng)),
                                360.f * u(rng));
        cv::Point2f p[4];
        r.points(p);
        std::vector<cv::Point> poly(p, p + 4);
        cv::fillConvexPoly(img, poly, cv::Scalar(20.0 + 60.0 * u(rng)), cv::LINE_AA);
    }
    cv::Mat noise(img.size(), CV_8S);
    cv::randn(noise, 0, 4);
    cv::add(img, noise, img, cv::noArray(), CV_8U);
    return img;
}

int run(const zt::bench::Args& args) {
    const int w = 640, h = 480;
    const double sigma = 0.8;
    const int rounds = args.rounds > 0 ? args.rounds : 60;
    cv::setNumThreads(1);  // single-threaded, like the CPU backend

    std::vector<cv::Mat> frames;
    for (unsigned s = 0; s < 4; ++s)
        frames.push_back(make_frame(w, h, s));
    std::size_t next = 0;
    auto frame = [&]() -> const cv::Mat& { return frames[next++ % frames.size()]; };
    auto view = [](const cv::Mat& m) {
        return zt::GrayView{m.data, m.cols, m.rows, static_cast<std::ptrdiff_t>(m.step)};
    };

    const zt_blur_coefs k = zt::blur_coefs_for_sigma(sigma);
    zt::PlaneSet planes;
    planes.resize(w, h);
    zt::CpuPlanes fast;
    cv::Mat f, blurred, gx, gy, mag, phase, blur8;
    const cv::Mat kx = (cv::Mat_<float>(1, 3) << -1, 0, 1), ky = kx.t();

    const std::vector<zt::bench::Candidate> candidates = {
        {"zynqtag optimized", [&] { fast.compute(view(frame()), k, planes.out()); }},
        {"zynqtag reference", [&] { zt::planes_reference(view(frame()), k, planes.out()); }},
        {"OpenCV float",
         [&] {
             frame().convertTo(f, CV_32F);
             cv::GaussianBlur(f, blurred, cv::Size(7, 7), sigma, sigma, cv::BORDER_REPLICATE);
             cv::filter2D(blurred, gx, CV_32F, kx, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
             cv::filter2D(blurred, gy, CV_32F, ky, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
             cv::magnitude(gx, gy, mag);
             cv::phase(gx, gy, phase);
             blurred.convertTo(blur8, CV_8U);
         }},
    };
    const auto t = zt::bench::compare(candidates, rounds);

    zt::bench::Report report("planes");
    report.info("frame", "640x480 GREY, sigma 0.8, blur + magnitude + theta planes");
    report.info("threads", 1);
    report.info("rounds", rounds);
    for (std::size_t i = 0; i < candidates.size(); ++i)
        report.row(candidates[i].name, {{"median_ms", t[i].median_ms},
                                        {"min_ms", t[i].min_ms},
                                        {"p90_ms", t[i].p90_ms},
                                        {"Mpixel/s", w * h / (t[i].median_ms * 1e3)}});
    const double vs_opencv = t[2].median_ms / t[0].median_ms;
    report.ratio("OpenCV float / zynqtag optimized", vs_opencv);
    report.ratio("zynqtag reference / zynqtag optimized", t[1].median_ms / t[0].median_ms);
    report.target("optimized >= 3x faster than OpenCV float", vs_opencv >= 3.0);
    report.print(args.json);
    return report.all_targets_met() ? 0 : 1;
}

}  // namespace

ZT_BENCH_MODE("planes", "pixel front: optimized vs reference vs OpenCV float (640x480)", run);
