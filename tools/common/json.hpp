// JSON output helpers shared by the command-line programs (zynqtag-bench,
// zynqtag-detect, zynqtag-render). Header-only: tools include it as
// "../common/json.hpp".
#pragma once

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

}  // namespace zt::tools
