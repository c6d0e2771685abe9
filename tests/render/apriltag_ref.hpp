// libapriltag's detector as a reference for the tests (host only).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "zynqtag/image.hpp"

namespace zt::testing {

struct RefDetection {
    std::string family;
    int id = 0;
    int hamming = 0;
    double margin = 0;
    std::array<std::array<double, 2>, 4> corners;  // apriltag 3's order and convention
    std::array<double, 2> center;
};

// Runs apriltag 3 (quad_decimate 1, sigma 0, refine_edges on, 1 thread) with
// one family on an 8-bit image.
std::vector<RefDetection> apriltag_detect(const Image<uint8_t>& img, const std::string& family,
                                          double quad_decimate = 1.0);

}  // namespace zt::testing
