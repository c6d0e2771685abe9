// MJPEG frames make no heap allocation once a first frame of the size has
// been decoded: every malloc-family call of the process is counted
// (tests/common/count_malloc.hpp), libjpeg-turbo's own included, over many
// frames of two real photos (640x480 and 1280x720) with corrupt and truncated
// frames among them. Also prints the decode time per frame (minimum of
// several runs) of each size, the luma alone and, for comparison, OpenCV's
// full colour decode.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <zynqtag/jpeg_gray.hpp>

// after every system header (it defines malloc and friends)
#include "../common/count_malloc.hpp"

namespace {

std::vector<uint8_t> bytes(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct Photo {
    const char* name;
    std::vector<uint8_t> jpg, cut, flipped;
    zt::Image<uint8_t> img;
};

}  // namespace

int main() {
    if (!zt::JpegGrayDecoder::available()) {
        std::printf("SKIP: built without libjpeg-turbo\n");
        return 0;
    }
    // the 640x480 photo, a 1280x720 one, and that one at 640x480 (a busier
    // 640x480 frame, as a webcam's MJPEG at quality 85)
    Photo photos[] = {{"apriltag_tag1_640_480.jpg", {}, {}, {}, {}},
                      {"2024_Amp_42in.jpg", {}, {}, {}, {}},
                      {"2024_Amp_42in.jpg at 640x480, quality 85", {}, {}, {}, {}}};
    for (Photo& p : photos) {
        if (&p == &photos[2]) {
            cv::Mat small;
            cv::resize(cv::imdecode(photos[1].jpg, cv::IMREAD_COLOR), small, cv::Size(640, 480), 0,
                       0, cv::INTER_AREA);
            cv::imencode(".jpg", small, p.jpg, {cv::IMWRITE_JPEG_QUALITY, 85});
        } else {
            p.jpg = bytes(std::string(ZT_REAL_DIR) + "/" + p.name);
        }
        const cv::Mat m = cv::imdecode(p.jpg, cv::IMREAD_GRAYSCALE);
        if (m.empty()) {
            std::printf("FAIL: cannot read %s/%s\n", ZT_REAL_DIR, p.name);
            return 1;
        }
        p.img.resize(m.cols, m.rows);
        p.cut.assign(p.jpg.begin(), p.jpg.begin() + static_cast<long>(p.jpg.size() * 2 / 3));
        // one bit flipped so that it makes a marker in the entropy-coded data
        std::size_t at = p.jpg.size() / 2;
        const auto& j = p.jpg;
        while (at + 1 < j.size() && !(j[at] != 0xff && __builtin_popcount(j[at] ^ 0xffu) == 1 &&
                                      j[at + 1] != 0 && (j[at + 1] & 0xf8) != 0xd0))
            ++at;
        p.flipped = p.jpg;
        p.flipped[at] = 0xff;
    }

    // the counter sees libjpeg's allocations: a new decoder's first frame makes some
    const long first = allocations_during([&] {
        zt::JpegGrayDecoder fresh;
        fresh.decode(photos[0].jpg.data(), photos[0].jpg.size(), photos[0].img.view());
    });
    std::printf("heap allocations of a new decoder and its first frame: %ld\n", first);
    if (first <= 0) {
        std::printf("FAIL: the counter saw no allocation\n");
        return 1;
    }

    zt::JpegGrayDecoder dec;
    // warm-up: the first frame of each size fills the decoder's arena
    for (Photo& p : photos)
        if (!dec.decode(p.jpg.data(), p.jpg.size(), p.img.view())) {
            std::printf("FAIL: %s: %s\n", p.name, dec.reason());
            return 1;
        }

    int good = 0, refused = 0;
    const long allocs = allocations_during([&] {
        for (int i = 0; i < 100; ++i)
            for (Photo& p : photos) {
                good += dec.decode(p.jpg.data(), p.jpg.size(), p.img.view());
                if (i % 10 == 0) {
                    refused += !dec.decode(p.cut.data(), p.cut.size(), p.img.view());
                    refused += !dec.decode(p.flipped.data(), p.flipped.size(), p.img.view());
                }
            }
    });
    std::printf("heap allocations over %d good and %d corrupt frames: %ld\n", good, refused,
                allocs);

    for (Photo& p : photos) {
        double gray = 1e9, colour = 1e9;
        for (int run = 0; run < 7; ++run) {
            auto t0 = std::chrono::steady_clock::now();
            for (int i = 0; i < 10; ++i)
                dec.decode(p.jpg.data(), p.jpg.size(), p.img.view());
            gray = std::min(gray, ms_since(t0) / 10);
            t0 = std::chrono::steady_clock::now();
            for (int i = 0; i < 10; ++i)
                cv::imdecode(p.jpg, cv::IMREAD_COLOR);
            colour = std::min(colour, ms_since(t0) / 10);
        }
        std::printf("%dx%d (%s): luma decode %.3f ms per frame, OpenCV colour decode %.3f ms\n",
                    p.img.width(), p.img.height(), p.name, gray, colour);
    }

    if (good != 300 || refused != 60) {
        std::printf("FAIL: expected 300 frames decoded and 60 refused\n");
        return 1;
    }
    if (allocs != 0) {
        std::printf("FAIL: steady-state JPEG frames allocated\n");
        return 1;
    }
    std::printf("PASS\n");
    return 0;
}
