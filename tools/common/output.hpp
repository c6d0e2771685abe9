// JSON output of the command-line programs, through nlohmann-json: numbers
// are numbers (shortest form that reads back the same), NaN and infinities
// become null, keys stay in the order written, and every object a program
// prints carries "schema": the version of its layout (docs/cli.md), bumped
// when a field changes meaning or goes away.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

namespace zt::tools {

using Json = nlohmann::ordered_json;

// The layout version of every JSON object the programs print.
constexpr int kJsonSchema = 2;

// A finite number (a whole one as an integer: 33, not 33.0), or null.
inline Json number(double v) {
    if (!std::isfinite(v))
        return nullptr;
    if (v == std::floor(v) && std::abs(v) < 9007199254740992.0)
        return static_cast<long long>(v);
    return v;
}

// v rounded to `decimals` places (timings in ms to the microsecond), or null.
inline Json rounded(double v, int decimals) {
    if (!std::isfinite(v))
        return nullptr;
    const double s = std::pow(10.0, decimals);
    return std::round(v * s) / s;
}

// The backend that made the planes as fields: kind ("cpu", "v4l2"), device
// (the node, or null), reason (why auto did not take the device, or null).
inline Json backend_json(const std::string& kind, const std::string& device,
                         const std::string& reason) {
    Json b;
    b["kind"] = kind;
    b["device"] = device.empty() ? Json(nullptr) : Json(device);
    b["reason"] = reason.empty() ? Json(nullptr) : Json(reason);
    return b;
}

// One JSON Lines record on stdout, flushed (a pipe reader sees each frame).
inline void print_line(const Json& j) {
    const std::string s = j.dump(-1, ' ', false, Json::error_handler_t::replace);
    std::fwrite(s.data(), 1, s.size(), stdout);
    std::fputc('\n', stdout);
    std::fflush(stdout);
}

}  // namespace zt::tools
