// zt-track-make-video OUT.avi FPS PATTERN: an MJPEG AVI from an image
// sequence (printf pattern, from index 0), with OpenCV's own AVI writer, so
// zynqtag-track's video path is tested without an external encoder.
// zt-track-make-video OUT-%d.jpg FPS PATTERN: the same frames as JPEG files
// (colour, YCbCr 4:2:0, as a webcam's MJPEG frames are), one per image; FPS
// is not used. The VM bench plays them through a V4L2 loopback device.
#include <cstdio>
#include <cstdlib>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

int main(int argc, char** argv) {
    if (argc != 4) {
        std::fprintf(stderr, "usage: zt-track-make-video OUT.avi|OUT-%%d.jpg FPS PATTERN\n");
        return 2;
    }
    const std::string out = argv[1];
    const bool files = out.find('%') != std::string::npos;
    cv::VideoWriter w;
    int n = 0;
    for (;; ++n) {
        char name[4096];
        std::snprintf(name, sizeof name, argv[3], n);
        cv::Mat g = cv::imread(name, cv::IMREAD_GRAYSCALE);
        if (g.empty())
            break;
        cv::Mat bgr;
        cv::cvtColor(g, bgr, cv::COLOR_GRAY2BGR);
        if (files) {
            char jpg[4096];
            std::snprintf(jpg, sizeof jpg, out.c_str(), n);
            if (!cv::imwrite(jpg, bgr, {cv::IMWRITE_JPEG_QUALITY, 95})) {
                std::fprintf(stderr, "zt-track-make-video: cannot write %s\n", jpg);
                return 1;
            }
            continue;
        }
        if (!w.isOpened() &&
            !w.open(argv[1], cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                    std::atof(argv[2]), bgr.size(), true)) {
            std::fprintf(stderr, "zt-track-make-video: cannot write %s\n", argv[1]);
            return 1;
        }
        w.set(cv::VIDEOWRITER_PROP_QUALITY, 98);
        w.write(bgr);
    }
    if (n == 0) {
        std::fprintf(stderr, "zt-track-make-video: no image matches %s\n", argv[3]);
        return 1;
    }
    std::printf("%s: %d frames\n", out.c_str(), n);
    return 0;
}
