// zt-detect-scenes: the detector on PGM files, one line per detection, with no
// dependency beyond libzynqtag, so the same program builds for the host and
// for armhf. tests/armhf runs both builds (the armhf one under qemu-arm user
// mode) on the same rendered scenes and compares their lines.
//   zt-detect-scenes [--family NAME]... FILE.pgm...
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <zynqtag/detector.hpp>
#include <zynqtag/error.hpp>

namespace {

std::vector<uint8_t> read_pgm(const std::string& path, int& w, int& h) {
    std::ifstream f(path, std::ios::binary);
    if (!f)
        throw zt::IoError(path + ": cannot open");
    std::string magic;
    int maxval = 0;
    f >> magic;
    auto skip = [&] {
        while (f >> std::ws && f.peek() == '#') {
            std::string line;
            std::getline(f, line);
        }
    };
    skip();
    f >> w;
    skip();
    f >> h;
    skip();
    f >> maxval;
    f.get();
    if (magic != "P5" || maxval != 255 || w <= 0 || h <= 0 || w > 4096 || h > 4096)
        throw zt::IoError(path + ": not an 8-bit binary PGM");
    std::vector<uint8_t> px(static_cast<size_t>(w) * h);
    if (!f.read(reinterpret_cast<char*>(px.data()), static_cast<std::streamsize>(px.size())))
        throw zt::IoError(path + ": truncated");
    return px;
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> fams, files;
    for (int i = 1; i < argc; i++) {
        if (std::strcmp(argv[i], "--family") == 0 && i + 1 < argc)
            fams.push_back(argv[++i]);
        else
            files.push_back(argv[i]);
    }
    if (fams.empty())
        fams.push_back("tag36h11");
    try {
        zt::Detector det(fams);
        for (const std::string& path : files) {
            int w = 0, h = 0;
            const std::vector<uint8_t> px = read_pgm(path, w, h);
            const auto& d = det.detect(zt::GrayView{px.data(), w, h, w});
            const size_t slash = path.find_last_of('/');
            const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
            std::printf("%s: %zu\n", name.c_str(), d.size());
            for (const zt::Detection& x : d) {
                std::printf("%s %s %d %d", name.c_str(), x.family, x.id, x.hamming);
                for (int k = 0; k < 4; k++)
                    std::printf(" %.6f %.6f", x.corners[k][0], x.corners[k][1]);
                std::printf("\n");
            }
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "zt-detect-scenes: %s\n", e.what());
        return 1;
    }
    return 0;
}
