// The detector's C API (zynqtag/zynqtag.h) over zt::Detector.
#include <zynqtag/zynqtag.h>

#include <memory>
#include <string>
#include <vector>

#include <zynqtag/detector.hpp>

#include "c_api.hpp"

using zt::capi::guard;
using zt::capi::null_arg;
using zt::capi::read_struct;

struct zt_detector {
    std::unique_ptr<zt::Detector> det;
    std::vector<zt_detection> results;  // reserved; reused frame after frame
};

namespace {

void convert(const std::vector<zt::Detection>& in, std::vector<zt_detection>& out) {
    out.clear();  // capacity kept: no allocation once it has grown
    for (const zt::Detection& d : in) {
        zt_detection c;
        std::memset(&c, 0, sizeof c);
        c.struct_size = sizeof c;
        c.family = d.family;
        c.id = d.id;
        c.hamming = d.hamming;
        c.margin = d.margin;
        std::memcpy(c.center, d.center, sizeof c.center);
        std::memcpy(c.corners, d.corners, sizeof c.corners);
        std::memcpy(c.H, d.H, sizeof c.H);
        out.push_back(c);
    }
}

}  // namespace

extern "C" {

zt_status zt_detector_create(const zt_detector_config* config, zt_detector** detector) {
    if (!config || !detector)
        return null_arg("zt_detector_create");
    *detector = nullptr;
    return guard([&] {
        zt_detector_config c;
        zt_detector_config_init(&c);
        read_struct(config, c, "zt_detector_create", "zt_detector_config");
        std::vector<std::string> fams;
        const std::string list = c.families ? c.families : "tag36h11";
        std::size_t p = 0;
        while (p <= list.size()) {
            const std::size_t q = std::min(list.find(',', p), list.size());
            if (q > p)
                fams.push_back(list.substr(p, q - p));
            p = q + 1;
        }
        if (fams.empty())
            throw zt::InvalidArgument("zt_detector_create: no family in '" + list + "'");
        zt::DetectorParams prm;
        prm.sigma = c.sigma;
        prm.threads = c.threads;
        prm.max_hamming = c.max_hamming;
        prm.decode_sharpening = c.decode_sharpening;
        prm.min_margin = c.min_margin;
        if (!(c.sigma >= 0 && c.sigma <= 2))
            throw zt::InvalidArgument("zt_detector_create: sigma " + std::to_string(c.sigma) +
                                      " out of 0..2");
        if (c.threads < 1 || c.threads > 64)
            throw zt::InvalidArgument("zt_detector_create: threads " + std::to_string(c.threads) +
                                      " out of 1..64");
        if (c.max_hamming < 0 || c.max_hamming > 3)
            throw zt::InvalidArgument("zt_detector_create: max_hamming " +
                                      std::to_string(c.max_hamming) + " out of 0..3");
        auto d = std::make_unique<zt_detector>();
        d->det = std::make_unique<zt::Detector>(fams, prm);
        d->results.reserve(64);
        *detector = d.release();
    });
}

void zt_detector_destroy(zt_detector* d) {
    delete d;
}

zt_status zt_detector_detect(zt_detector* d, const uint8_t* gray, int width, int height,
                             ptrdiff_t stride, int* count) {
    if (count)
        *count = 0;
    if (!d || !gray || !count)
        return null_arg("zt_detector_detect");
    return guard([&] {
        if (width < 1 || height < 1 || stride < width)
            throw zt::InvalidArgument("zt_detector_detect: bad frame " + std::to_string(width) +
                                      "x" + std::to_string(height) + " with stride " +
                                      std::to_string(stride));
        convert(d->det->detect(zt::GrayView{gray, width, height, stride}), d->results);
        *count = static_cast<int>(d->results.size());
    });
}

zt_status zt_detector_detect_planes(zt_detector* d, const uint8_t* gray, ptrdiff_t gray_stride,
                                    const zt_planes* planes, int* count) {
    if (count)
        *count = 0;
    if (!d || !planes || !count)
        return null_arg("zt_detector_detect_planes");
    return guard([&] {
        zt_planes p;
        zt_planes_init(&p);
        read_struct(planes, p, "zt_detector_detect_planes", "zt_planes");
        if (!p.mag || !p.theta)
            throw zt::InvalidArgument("zt_detector_detect_planes: mag and theta planes needed");
        if (gray && gray_stride < p.width)
            throw zt::InvalidArgument("zt_detector_detect_planes: gray stride " +
                                      std::to_string(gray_stride) + " below the width " +
                                      std::to_string(p.width));
        zt::PlanesIn in;
        if (p.blur)
            in.blur = {p.blur, p.width, p.height, p.blur_stride};
        in.mag = {p.mag, p.width, p.height, p.mag_stride};
        in.theta = {p.theta, p.width, p.height, p.theta_stride};
        const zt::GrayView g =
            gray ? zt::GrayView{gray, p.width, p.height, gray_stride} : zt::GrayView{};
        convert(d->det->detect(g, in), d->results);
        *count = static_cast<int>(d->results.size());
    });
}

const zt_detection* zt_detector_get(const zt_detector* d, int i) {
    if (!d || i < 0 || static_cast<std::size_t>(i) >= d->results.size())
        return nullptr;
    return &d->results[static_cast<std::size_t>(i)];
}

}  // extern "C"
