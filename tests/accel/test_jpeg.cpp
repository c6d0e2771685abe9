// MJPEG cameras without a camera (no UVC device here, and vivid makes no
// MJPEG): the decoder on the real photos of ../shared/real against OpenCV's
// decode, corrupt and truncated frames, and the format choice on made-up
// format lists as VIDIOC_ENUM_FMT / VIDIOC_ENUM_FRAMESIZES give them.
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <dirent.h>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <zynqtag/camera_source.hpp>
#include <zynqtag/error.hpp>
#include <zynqtag/jpeg_gray.hpp>

#ifdef ZT_TEST_LIBJPEG  // libjpeg's encoder, for the camera subsamplings
// jpeglib.h needs FILE and size_t first (cstdio above)
#include <jpeglib.h>
#endif

namespace {

std::vector<std::string> real_jpegs() {
    std::vector<std::string> out;
    if (DIR* d = opendir(ZT_REAL_DIR)) {
        while (dirent* e = readdir(d)) {
            const std::string n = e->d_name;
            if (n.size() > 4 && n.compare(n.size() - 4, 4, ".jpg") == 0)
                out.push_back(std::string(ZT_REAL_DIR) + "/" + n);
        }
        closedir(d);
    }
    std::sort(out.begin(), out.end());
    return out;
}

std::vector<uint8_t> bytes(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

cv::Mat to_mat(zt::Image<uint8_t>& img) {
    auto v = img.view();
    return cv::Mat(v.height, v.width, CV_8UC1, v.data, static_cast<std::size_t>(v.stride));
}

// The photo decoded by zynqtag; fails the test if it does not decode.
cv::Mat decode(zt::JpegGrayDecoder& dec, const std::vector<uint8_t>& jpg, zt::Image<uint8_t>& img) {
    cv::Mat ref = cv::imdecode(jpg, cv::IMREAD_GRAYSCALE);
    img.resize(ref.cols, ref.rows);
    EXPECT_TRUE(dec.decode(jpg.data(), jpg.size(), img.view())) << dec.reason();
    return to_mat(img);
}

#ifdef ZT_TEST_LIBJPEG
// BGR encoded by libjpeg at quality 85 with luma sampling h x v (chroma 1 x
// 1); h == 0: the gray of it as a one-component JPEG.
std::vector<uint8_t> encode(const cv::Mat& bgr, int h, int v) {
    cv::Mat src;
    if (h == 0)
        cv::cvtColor(bgr, src, cv::COLOR_BGR2GRAY);
    else
        cv::cvtColor(bgr, src, cv::COLOR_BGR2RGB);
    jpeg_compress_struct c{};
    jpeg_error_mgr err{};
    c.err = jpeg_std_error(&err);
    jpeg_create_compress(&c);
    unsigned char* out = nullptr;
    unsigned long size = 0;
    jpeg_mem_dest(&c, &out, &size);
    c.image_width = static_cast<JDIMENSION>(src.cols);
    c.image_height = static_cast<JDIMENSION>(src.rows);
    c.input_components = h == 0 ? 1 : 3;
    c.in_color_space = h == 0 ? JCS_GRAYSCALE : JCS_RGB;
    jpeg_set_defaults(&c);
    jpeg_set_quality(&c, 85, TRUE);
    if (h) {
        c.comp_info[0].h_samp_factor = h;
        c.comp_info[0].v_samp_factor = v;
    }
    jpeg_start_compress(&c, TRUE);
    while (c.next_scanline < c.image_height) {
        JSAMPROW row = src.ptr(static_cast<int>(c.next_scanline));
        jpeg_write_scanlines(&c, &row, 1);
    }
    jpeg_finish_compress(&c);
    std::vector<uint8_t> jpg(out, out + size);
    jpeg_destroy_compress(&c);
    std::free(out);
    return jpg;
}
#endif

}  // namespace

// The luma, pixel for pixel what OpenCV's IMREAD_GRAYSCALE gives (its own
// libjpeg call asks JCS_GRAYSCALE too). Against OpenCV's colour decode turned
// to gray (YCbCr -> RGB, clamped, -> Y) the difference is reported: at most
// 1 (the rounding of two conversions) but where YCbCr -> RGB clamped a
// channel, i.e. where the colour path loses the luma and ours does not.
TEST(JpegGray, RealPhotosMatchOpenCvPixelForPixel) {
    if (!zt::JpegGrayDecoder::available())
        GTEST_SKIP() << "built without libjpeg-turbo";
    const auto files = real_jpegs();
    ASSERT_GE(files.size(), 3u) << "no JPEG photos in " ZT_REAL_DIR;
    zt::JpegGrayDecoder dec;
    zt::Image<uint8_t> img;
    int max_colour = 0;
    long over1 = 0, total = 0, over1_unclamped = 0;
    for (const std::string& f : files) {
        SCOPED_TRACE(f);
        const auto jpg = bytes(f);
        const cv::Mat ours = decode(dec, jpg, img);
        const cv::Mat ref = cv::imdecode(jpg, cv::IMREAD_GRAYSCALE);
        ASSERT_EQ(cv::countNonZero(ours != ref), 0);
        cv::Mat colour = cv::imdecode(jpg, cv::IMREAD_COLOR), y, diff;
        cv::cvtColor(colour, y, cv::COLOR_BGR2GRAY);
        cv::absdiff(ours, y, diff);
        double mx = 0;
        cv::minMaxLoc(diff, nullptr, &mx);
        max_colour = std::max(max_colour, static_cast<int>(mx));
        over1 += cv::countNonZero(diff > 1);
        total += diff.total();
        // beyond rounding only where YCbCr -> RGB clamped a channel
        cv::Mat lo, hi, clamped;
        cv::reduce(colour.reshape(1, colour.rows * colour.cols), lo, 1, cv::REDUCE_MIN);
        cv::reduce(colour.reshape(1, colour.rows * colour.cols), hi, 1, cv::REDUCE_MAX);
        clamped = cv::Mat((lo == 0) | (hi == 255)).reshape(1, colour.rows);
        over1_unclamped += cv::countNonZero((diff > 1) & ~clamped);
    }
    std::printf(
        "%zu photos: identical to IMREAD_GRAYSCALE; against IMREAD_COLOR + BGR2GRAY: max "
        "difference %d, %ld of %ld pixels differ by more than 1, %ld of them with no RGB channel "
        "at 0 or 255\n",
        files.size(), max_colour, over1, total, over1_unclamped);
    EXPECT_EQ(over1_unclamped, 0);
    EXPECT_EQ(dec.decoded(), files.size());
    EXPECT_EQ(dec.failed(), 0u);
}

#ifdef ZT_TEST_LIBJPEG
// What webcams send: 4:2:2 (most UVC MJPEG), 4:2:0, 4:4:4 and plain gray,
// re-encoded from a real photo by libjpeg's encoder (OpenCV 4.6's cannot
// choose the subsampling).
TEST(JpegGray, CameraSubsamplingsMatchOpenCv) {
    if (!zt::JpegGrayDecoder::available())
        GTEST_SKIP() << "built without libjpeg-turbo";
    const auto files = real_jpegs();
    ASSERT_FALSE(files.empty());
    const cv::Mat colour = cv::imread(files.front(), cv::IMREAD_COLOR);
    zt::JpegGrayDecoder dec;
    zt::Image<uint8_t> img;
    struct Case {
        const char* name;
        int h, v;  // luma sampling factors; 0: a one-component (gray) JPEG
    };
    for (const Case& c :
         {Case{"4:2:2", 2, 1}, Case{"4:2:0", 2, 2}, Case{"4:4:4", 1, 1}, Case{"gray", 0, 0}}) {
        SCOPED_TRACE(c.name);
        const std::vector<uint8_t> jpg = encode(colour, c.h, c.v);
        ASSERT_FALSE(jpg.empty());
        const cv::Mat ours = decode(dec, jpg, img);
        EXPECT_EQ(cv::countNonZero(ours != cv::imdecode(jpg, cv::IMREAD_GRAYSCALE)), 0);
    }
}
#endif

// Many UVC cameras send MJPEG without Huffman tables (the AVI1 convention:
// the decoder is to use the standard ones of JPEG's Annex K); libjpeg-turbo
// supplies them. A frame encoded with the standard tables, its DHT segments
// taken out, decodes to the same pixels.
TEST(JpegGray, MjpegWithoutHuffmanTables) {
    if (!zt::JpegGrayDecoder::available())
        GTEST_SKIP() << "built without libjpeg-turbo";
    const auto files = real_jpegs();
    ASSERT_FALSE(files.empty());
    std::vector<uint8_t> jpg;  // OpenCV encodes with the standard tables (no optimize_coding)
    ASSERT_TRUE(cv::imencode(".jpg", cv::imread(files.front(), cv::IMREAD_COLOR), jpg,
                             {cv::IMWRITE_JPEG_QUALITY, 80}));
    std::vector<uint8_t> mjpeg(jpg.begin(), jpg.begin() + 2);  // SOI
    std::size_t p = 2;
    int dropped = 0;
    while (p + 4 <= jpg.size() && jpg[p] == 0xff && jpg[p + 1] != 0xda) {
        const std::size_t len = 2u + (jpg[p + 2] << 8 | jpg[p + 3]);
        if (jpg[p + 1] == 0xc4)
            ++dropped;
        else
            mjpeg.insert(mjpeg.end(), jpg.begin() + static_cast<long>(p),
                         jpg.begin() + static_cast<long>(p + len));
        p += len;
    }
    mjpeg.insert(mjpeg.end(), jpg.begin() + static_cast<long>(p), jpg.end());  // SOS to EOI
    ASSERT_GT(dropped, 0);
    zt::JpegGrayDecoder dec;
    zt::Image<uint8_t> img;
    const cv::Mat want = decode(dec, jpg, img).clone();
    ASSERT_TRUE(dec.decode(mjpeg.data(), mjpeg.size(), img.view())) << dec.reason();
    EXPECT_EQ(cv::countNonZero(to_mat(img) != want), 0);
}

// Truncated (UVC drops the tail of a frame when the USB bus is busy) and
// bit-flipped frames are refused with a reason, and the next good frame
// decodes as before.
TEST(JpegGray, CorruptFramesRefusedAndTheStreamGoesOn) {
    if (!zt::JpegGrayDecoder::available())
        GTEST_SKIP() << "built without libjpeg-turbo";
    const auto files = real_jpegs();
    ASSERT_FALSE(files.empty());
    const auto good = bytes(files.front());
    zt::JpegGrayDecoder dec;
    zt::Image<uint8_t> img;
    const cv::Mat want = decode(dec, good, img).clone();

    for (double keep : {0.9, 0.5, 0.1, 0.01}) {
        std::vector<uint8_t> cut(good.begin(),
                                 good.begin() + static_cast<long>(good.size() * keep));
        EXPECT_FALSE(dec.decode(cut.data(), cut.size(), img.view())) << "kept " << keep;
        EXPECT_STRNE(dec.reason(), "");
        std::printf("truncated to %.0f%%: %s\n", keep * 100, dec.reason());
    }

    // A flipped bit that makes a marker (0xFF then neither a stuffed 0x00 nor
    // a restart marker) in the entropy-coded data: libjpeg warns, refused.
    std::size_t at = good.size() / 2;
    while (at + 1 < good.size() &&
           !(good[at] != 0xff && __builtin_popcount(good[at] ^ 0xffu) == 1 && good[at + 1] != 0 &&
             (good[at + 1] & 0xf8) != 0xd0 && good[at - 1] != 0xff))
        ++at;
    ASSERT_LT(at + 1, good.size());
    std::vector<uint8_t> marker = good;
    marker[at] = 0xff;
    EXPECT_FALSE(dec.decode(marker.data(), marker.size(), img.view()));
    std::printf("bit flipped into a marker at byte %zu: %s\n", at, dec.reason());

    // One flipped bit at 40 places through the entropy-coded data: never a
    // crash; refused when the Huffman decoding loses step. A flip inside a
    // coefficient's magnitude bits, or one that another code of the same
    // length absorbs, is valid JPEG: no decoder can tell, the pixels change.
    const std::size_t scan = good.size() / 4, span = good.size() - scan - 16;
    int refused = 0, silent = 0;
    for (int k = 0; k < 40; ++k) {
        std::vector<uint8_t> bad = good;
        bad[scan + span * static_cast<std::size_t>(k) / 40] ^= static_cast<uint8_t>(1u << (k % 8));
        if (!dec.decode(bad.data(), bad.size(), img.view()))
            ++refused;
        else
            silent += cv::countNonZero(to_mat(img) != want) > 0;
    }
    std::printf(
        "one bit flipped at 40 places: %d refused, %d decoded with other pixels, %d the same\n",
        refused, silent, 40 - refused - silent);
    EXPECT_GT(refused, 0);

    // not JPEG at all, empty, a header alone, another size
    std::vector<uint8_t> noise(4096);
    for (std::size_t i = 0; i < noise.size(); ++i)
        noise[i] = static_cast<uint8_t>(i * 2654435761u >> 13);
    EXPECT_FALSE(dec.decode(noise.data(), noise.size(), img.view()));
    EXPECT_FALSE(dec.decode(good.data(), 0, img.view()));
    EXPECT_FALSE(dec.decode(good.data(), 200, img.view()));
    zt::Image<uint8_t> other(want.cols / 2, want.rows);
    EXPECT_FALSE(dec.decode(good.data(), good.size(), other.view()));
    EXPECT_NE(std::string(dec.reason()).find("the frame"), std::string::npos) << dec.reason();

    ASSERT_TRUE(dec.decode(good.data(), good.size(), img.view())) << dec.reason();
    EXPECT_EQ(cv::countNonZero(to_mat(img) != want), 0);
    EXPECT_STREQ(dec.reason(), "");
}

// ---- the format choice ------------------------------------------------------

namespace {

zt::CaptureOffer offer(uint32_t f, std::vector<std::pair<int, int>> sizes) {
    zt::CaptureOffer o;
    o.fourcc = f;
    for (auto [w, h] : sizes) {
        zt::CaptureOffer::Sizes s;
        s.min_w = s.max_w = w;
        s.min_h = s.max_h = h;
        o.sizes.push_back(s);
    }
    return o;
}

// A typical UVC webcam: YUYV up to 640x480, MJPEG up to 1080p.
const std::vector<zt::CaptureOffer> kWebcam = {
    offer(V4L2_PIX_FMT_MJPEG, {{1920, 1080}, {1280, 720}, {640, 480}, {320, 240}}),
    offer(V4L2_PIX_FMT_YUYV, {{640, 480}, {320, 240}}),
};

}  // namespace

TEST(CaptureFormat, RawFirstMjpegOnlyWhenNothingElseFitsTheSize) {
    zt::CaptureChoice c = zt::choose_capture_format(kWebcam, 640, 480);
    EXPECT_EQ(c.fourcc, V4L2_PIX_FMT_YUYV);
    EXPECT_FALSE(c.decoded);
    EXPECT_EQ(c.why, "");

    c = zt::choose_capture_format(kWebcam, 1280, 720);
    if (zt::JpegGrayDecoder::available()) {
        EXPECT_EQ(c.fourcc, V4L2_PIX_FMT_MJPEG);
        EXPECT_TRUE(c.decoded);
        EXPECT_NE(c.why.find("no GREY, NV12, NV12M or YUYV at 1280x720: MJPG"), std::string::npos)
            << c.why;
    } else {  // refused by name
        EXPECT_EQ(c.fourcc, 0u);
        EXPECT_NE(c.why.find("1280x720 as MJPG only"), std::string::npos) << c.why;
        EXPECT_NE(c.why.find("libjpeg-turbo"), std::string::npos) << c.why;
    }
}

TEST(CaptureFormat, PreferenceAmongRawFormats) {
    const std::vector<zt::CaptureOffer> all = {
        offer(V4L2_PIX_FMT_MJPEG, {{640, 480}}), offer(V4L2_PIX_FMT_YUYV, {{640, 480}}),
        offer(V4L2_PIX_FMT_NV12, {{640, 480}}), offer(V4L2_PIX_FMT_GREY, {{640, 480}})};
    EXPECT_EQ(zt::choose_capture_format(all, 640, 480).fourcc, V4L2_PIX_FMT_GREY);
    EXPECT_EQ(zt::choose_capture_format({all[0], all[1], all[2]}, 640, 480).fourcc,
              V4L2_PIX_FMT_NV12);
    EXPECT_EQ(zt::choose_capture_format({all[0], all[1]}, 640, 480).fourcc, V4L2_PIX_FMT_YUYV);
    // GREY at another size only: YUYV at this one wins over it
    const std::vector<zt::CaptureOffer> mixed = {offer(V4L2_PIX_FMT_GREY, {{752, 480}}),
                                                 offer(V4L2_PIX_FMT_YUYV, {{640, 480}})};
    EXPECT_EQ(zt::choose_capture_format(mixed, 640, 480).fourcc, V4L2_PIX_FMT_YUYV);
    EXPECT_EQ(zt::choose_capture_format(mixed, 752, 480).fourcc, V4L2_PIX_FMT_GREY);
}

TEST(CaptureFormat, StepwiseAndUnlistedSizes) {
    zt::CaptureOffer nv12;
    nv12.fourcc = V4L2_PIX_FMT_NV12;
    nv12.sizes.push_back({16, 1920, 16, 16, 1088, 8});
    EXPECT_TRUE(nv12.fits(1280, 720));
    EXPECT_FALSE(nv12.fits(1282, 720));
    EXPECT_FALSE(nv12.fits(2560, 1440));
    const std::vector<zt::CaptureOffer> l = {offer(V4L2_PIX_FMT_MJPEG, {{1280, 720}}), nv12};
    EXPECT_EQ(zt::choose_capture_format(l, 1280, 720).fourcc, V4L2_PIX_FMT_NV12);
    // a driver that lists no sizes: taken as fitting (VIDIOC_S_FMT decides)
    EXPECT_TRUE(offer(V4L2_PIX_FMT_GREY, {}).fits(1234, 567));
    EXPECT_EQ(
        zt::choose_capture_format(
            {offer(V4L2_PIX_FMT_MJPEG, {{1280, 720}}), offer(V4L2_PIX_FMT_YUYV, {})}, 1280, 720)
            .fourcc,
        V4L2_PIX_FMT_YUYV);
}

TEST(CaptureFormat, AskedFormatAndNothingUsable) {
    zt::CaptureChoice c = zt::choose_capture_format(kWebcam, 640, 480, V4L2_PIX_FMT_MJPEG);
    if (zt::JpegGrayDecoder::available()) {
        EXPECT_EQ(c.fourcc, V4L2_PIX_FMT_MJPEG);
        EXPECT_TRUE(c.decoded);
        EXPECT_NE(c.why.find("as asked"), std::string::npos) << c.why;
    } else {
        EXPECT_EQ(c.fourcc, 0u);
        EXPECT_NE(c.why.find("MJPG asked, but"), std::string::npos) << c.why;
    }
    c = zt::choose_capture_format(kWebcam, 640, 480, V4L2_PIX_FMT_NV12);
    EXPECT_EQ(c.fourcc, 0u);
    EXPECT_EQ(c.why, "the camera does not offer NV12 (it offers MJPG, YUYV)");

    // no size fits anywhere: the first raw format (S_FMT then names its size)
    c = zt::choose_capture_format(kWebcam, 800, 600);
    EXPECT_EQ(c.fourcc, V4L2_PIX_FMT_YUYV);
    // MJPEG only, at other sizes
    c = zt::choose_capture_format({kWebcam[0]}, 800, 600);
    EXPECT_EQ(c.fourcc, zt::JpegGrayDecoder::available() ? V4L2_PIX_FMT_MJPEG : 0u) << c.why;
    // nothing zynqtag reads
    c = zt::choose_capture_format({offer(V4L2_PIX_FMT_H264, {{1280, 720}})}, 1280, 720);
    EXPECT_EQ(c.fourcc, 0u);
    EXPECT_EQ(c.why, "none of GREY, NV12, NV12M, YUYV, MJPEG, JPEG (the camera offers H264)");
    c = zt::choose_capture_format({}, 640, 480);
    EXPECT_EQ(c.fourcc, 0u);
}

TEST(JpegGray, RefusedByNameWithoutLibjpeg) {
    if (zt::JpegGrayDecoder::available())
        GTEST_SKIP() << "this build decodes JPEG";
    try {
        zt::JpegGrayDecoder dec;
        FAIL() << "constructed without libjpeg-turbo";
    } catch (const zt::InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("libjpeg62-turbo-dev"), std::string::npos);
    }
}
