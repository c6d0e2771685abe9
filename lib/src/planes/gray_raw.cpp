// Raw 8-bit gray input (zynqtag-planes --gray-raw WxH): the size given by the
// user, the pixels from a file or pipe.
#include <cctype>
#include <istream>
#include <string>

#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/error.hpp>

namespace zt {
namespace {

// A decimal number of at most 9 digits at s[pos]; advances pos. -1 if none.
int parse_dim(const std::string& s, std::size_t& pos) {
    const std::size_t start = pos;
    int v = 0;
    while (pos < s.size() && std::isdigit(static_cast<unsigned char>(s[pos])) && pos - start < 9)
        v = v * 10 + (s[pos++] - '0');
    return pos == start ? -1 : v;
}

}  // namespace

void parse_frame_size(const std::string& spec, int& width, int& height) {
    std::size_t pos = 0;
    const int w = parse_dim(spec, pos);
    const bool sep = w >= 0 && pos < spec.size() && (spec[pos] == 'x' || spec[pos] == 'X');
    pos += sep;
    const int h = sep ? parse_dim(spec, pos) : -1;
    if (h < 0 || pos != spec.size())
        throw InvalidArgument("'" + spec + "': expected WxH, e.g. 640x480");
    check_cpu_frame_size(w, h);
    width = w;
    height = h;
}

Image<uint8_t> read_gray_raw(std::istream& in, const std::string& size, const std::string& name) {
    int w = 0, h = 0;
    parse_frame_size(size, w, h);
    const std::streamsize need = static_cast<std::streamsize>(w) * h;
    // A seekable input (a file) that is too short fails before the frame is
    // allocated; a pipe is read as it comes.
    const std::streampos here = in.tellg();
    if (here != std::streampos(-1)) {
        in.seekg(0, std::ios::end);
        const std::streampos end = in.tellg();
        in.clear();
        in.seekg(here);
        if (end != std::streampos(-1) && end - here < need)
            throw IoError(name + ": " + std::to_string(end - here) + " bytes, shorter than " +
                          std::to_string(w) + "x" + std::to_string(h) + " = " +
                          std::to_string(need) + " bytes of gray");
    }
    Image<uint8_t> img(w, h);
    for (int y = 0; y < h; ++y) {
        in.read(reinterpret_cast<char*>(img.view().row(y)), w);
        if (in.gcount() != w)
            throw IoError(name + ": " +
                          std::to_string(static_cast<std::streamsize>(y) * w +
                                         (in.gcount() > 0 ? in.gcount() : 0)) +
                          " bytes, shorter than " + std::to_string(w) + "x" + std::to_string(h) +
                          " = " + std::to_string(need) + " bytes of gray");
    }
    return img;
}

}  // namespace zt
