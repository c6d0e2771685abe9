// zt-a9-prepare: turns photos into the cost model's frames: 8-bit gray PGM,
// 640x480 (the centre cropped to 4:3, then scaled with pixel-area averaging),
// as a 640x480 camera would deliver them. Host only (OpenCV).
#include <cstdio>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

int main(int argc, char** argv) {
    if (argc < 3 || std::string(argv[1]) == "--help") {
        std::fputs("usage: zt-a9-prepare OUTDIR IMAGE...\n", argc < 3 ? stderr : stdout);
        return argc < 3 ? 2 : 0;
    }
    const std::string out = argv[1];
    for (int i = 2; i < argc; i++) {
        const std::string path = argv[i];
        cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
        if (m.empty()) {
            std::fprintf(stderr, "zt-a9-prepare: %s: cannot read the picture\n", path.c_str());
            return 1;
        }
        int w = m.cols, h = m.rows;
        if (w * 3 > h * 4)
            w = h * 4 / 3;
        else
            h = w * 3 / 4;
        cv::Mat crop = m(cv::Rect((m.cols - w) / 2, (m.rows - h) / 2, w, h)), g;
        cv::resize(crop, g, cv::Size(640, 480), 0, 0, w > 640 ? cv::INTER_AREA : cv::INTER_LINEAR);
        std::string name = path.substr(path.find_last_of('/') + 1);
        name = name.substr(0, name.find_last_of('.'));
        const std::string dst = out + "/" + name + ".pgm";
        if (!cv::imwrite(dst, g)) {
            std::fprintf(stderr, "zt-a9-prepare: %s: cannot write\n", dst.c_str());
            return 1;
        }
    }
    return 0;
}
