// zt-test-to-pgm IN OUT: writes a picture as binary 8-bit PGM, decoded as the
// programs decode it (zt::tools::read_gray_picture, OpenCV), so the Python
// tests give the module the same pixels zynqtag-detect and -planes see
// without a decoder of their own (JPEG decoders differ in the last bit).
#include <cstdio>
#include <exception>
#include <fstream>

#include "media.hpp"

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: zt-test-to-pgm IN OUT\n");
        return 2;
    }
    try {
        const cv::Mat m = zt::tools::read_gray_picture(argv[1]);
        std::ofstream f(argv[2], std::ios::binary);
        f << "P5\n" << m.cols << " " << m.rows << "\n255\n";
        for (int y = 0; y < m.rows; ++y)
            f.write(reinterpret_cast<const char*>(m.ptr(y)), m.cols);
        if (!f.flush())
            throw std::runtime_error(std::string(argv[2]) + ": cannot write");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "zt-test-to-pgm: %s\n", e.what());
        return 1;
    }
    return 0;
}
