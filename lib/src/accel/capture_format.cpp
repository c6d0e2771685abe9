// zt::choose_capture_format: which of a camera's formats to capture in. Raw
// formats first (their luma goes to the accelerator as it is, or by a byte
// copy); MJPEG / JPEG cost a decode per frame on the A9, so only when no raw
// format comes at the asked size.
#include <zynqtag/camera_source.hpp>

#include <linux/videodev2.h>

#include <zynqtag/jpeg_gray.hpp>

#include "accel/v4l2_device.hpp"

namespace zt {

namespace {

constexpr uint32_t kRaw[] = {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_NV12, V4L2_PIX_FMT_NV12M,
                             V4L2_PIX_FMT_YUYV};
constexpr uint32_t kJpeg[] = {V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_JPEG};

bool is_jpeg(uint32_t f) {
    return f == V4L2_PIX_FMT_MJPEG || f == V4L2_PIX_FMT_JPEG;
}

const CaptureOffer* find(const std::vector<CaptureOffer>& offers, uint32_t f) {
    for (const CaptureOffer& o : offers)
        if (o.fourcc == f)
            return &o;
    return nullptr;
}

std::string offered(const std::vector<CaptureOffer>& offers) {
    std::string s;
    for (const CaptureOffer& o : offers)
        s += (s.empty() ? "" : ", ") + detail::fourcc_str(o.fourcc);
    return s.empty() ? "nothing" : s;
}

const char* const kNoJpeg =
    "this libzynqtag was built without libjpeg-turbo (Debian: libjpeg62-turbo-dev)";

}  // namespace

bool CaptureOffer::fits(int width, int height) const {
    if (sizes.empty())
        return true;
    for (const Sizes& s : sizes) {
        if (width < s.min_w || width > s.max_w || height < s.min_h || height > s.max_h)
            continue;
        if (s.step_w > 1 && (width - s.min_w) % s.step_w)
            continue;
        if (s.step_h > 1 && (height - s.min_h) % s.step_h)
            continue;
        return true;
    }
    return false;
}

CaptureChoice choose_capture_format(const std::vector<CaptureOffer>& offers, int width, int height,
                                    uint32_t asked) {
    CaptureChoice c;
    const std::string size = std::to_string(width) + "x" + std::to_string(height);
    if (asked) {
        if (!find(offers, asked)) {
            c.why = "the camera does not offer " + detail::fourcc_str(asked) + " (it offers " +
                    offered(offers) + ")";
        } else if (is_jpeg(asked) && !JpegGrayDecoder::available()) {
            c.why = detail::fourcc_str(asked) + " asked, but " + kNoJpeg;
        } else {
            c.fourcc = asked;
            c.decoded = is_jpeg(asked);
            if (c.decoded)
                c.why = detail::fourcc_str(asked) + " as asked: frames decoded to gray on the CPU";
        }
        return c;
    }
    for (uint32_t f : kRaw)
        if (const CaptureOffer* o = find(offers, f); o && o->fits(width, height)) {
            c.fourcc = f;
            return c;
        }
    for (uint32_t f : kJpeg)
        if (const CaptureOffer* o = find(offers, f); o && o->fits(width, height)) {
            if (!JpegGrayDecoder::available()) {
                c.why = "the camera offers " + size + " as " + detail::fourcc_str(f) +
                        " only, and " + kNoJpeg;
                return c;
            }
            c.fourcc = f;
            c.decoded = true;
            c.why = "the camera offers no GREY, NV12, NV12M or YUYV at " + size + ": " +
                    detail::fourcc_str(f) + ", each frame decoded to gray on the CPU";
            return c;
        }
    // Nothing lists the size: the first raw format, and VIDIOC_S_FMT's answer
    // names the size the camera takes instead.
    for (uint32_t f : kRaw)
        if (find(offers, f)) {
            c.fourcc = f;
            return c;
        }
    for (uint32_t f : kJpeg)
        if (find(offers, f) && JpegGrayDecoder::available()) {
            c.fourcc = f;
            c.decoded = true;
            c.why = "the camera offers no GREY, NV12, NV12M or YUYV: " + detail::fourcc_str(f) +
                    ", each frame decoded to gray on the CPU";
            return c;
        }
    const bool jpeg = find(offers, kJpeg[0]) || find(offers, kJpeg[1]);
    c.why = (jpeg ? std::string("MJPEG / JPEG only, and ") + kNoJpeg
                  : std::string("none of GREY, NV12, NV12M, YUYV, MJPEG, JPEG")) +
            " (the camera offers " + offered(offers) + ")";
    return c;
}

}  // namespace zt
