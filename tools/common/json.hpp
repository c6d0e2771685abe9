// JSON output helpers shared by the command-line programs (zynqtag-bench,
// zynqtag-detect, zynqtag-render). Header-only: tools include it as
// "../common/json.hpp".
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>

namespace zt::tools {

// s as the inside of a JSON string: quotes, backslashes and control characters escaped.
inline std::string json_escape(const std::string& s) {
    std::string out;
    out.reserve(s.size());
    for (char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned char>(c));
            out += buf;
        } else {
            out += c;
        }
    }
    return out;
}

// A number with 10 significant digits; JSON has no NaN or infinity: null.
inline std::string json_number(double v) {
    if (!std::isfinite(v))
        return "null";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
}

// [a0, a1, ...]
template <std::size_t N>
std::string json_array(const std::array<double, N>& a) {
    std::string out = "[";
    for (std::size_t i = 0; i < N; ++i)
        out += (i ? ", " : "") + json_number(a[i]);
    return out + "]";
}

}  // namespace zt::tools
