// Tag families: the code books and bit layouts of Debian's libapriltag
// (apriltag 3), copied into zynqtag's own form once, when a detector is set up.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <zynqtag/export.h>

extern "C" {
struct apriltag_family;  // libapriltag's apriltag_family_t
}

namespace zt {

// One family. Bit i of a code (most significant first) is the cell at
// (bit_x[i], bit_y[i]), in cells from the top-left corner of the quad that
// the detector finds (the border); cells outside the border have negative
// or >= width_at_border coordinates (tagStandard41h12, tagCircle21h7, ...).
struct ZT_EXPORT TagFamily {
    std::string name;              // "tag36h11"
    int nbits = 0;                 // bits per code
    int min_hamming = 0;           // minimum distance between two codes (the "h11")
    int width_at_border = 0;       // cells across the border square (the quad)
    int total_width = 0;           // cells across the whole tag
    bool reversed_border = false;  // border lighter than its outside (white quad on black)
    std::vector<uint64_t> codes;
    std::vector<int> bit_x;
    std::vector<int> bit_y;
};

// Names of every family libapriltag ships, tag36h11 first.
ZT_EXPORT const std::vector<std::string>& family_names();

// The family of that name; throws InvalidArgument naming the known ones.
ZT_EXPORT TagFamily load_family(const std::string& name);

// libapriltag's own family object of that name (tag36h11_create(), ...),
// created on first use and kept until the process exits; for tools and tests
// that render tags or call libapriltag. Thread-safe. Throws InvalidArgument.
ZT_EXPORT apriltag_family* apriltag_family_of(const std::string& name);

}  // namespace zt
