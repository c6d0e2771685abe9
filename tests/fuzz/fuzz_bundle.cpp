// libFuzzer target: bundle layout files (FAMILY ID SIZE X Y Z [RX RY RZ]
// lines) through zt::parse_bundle. A bad file must end in zt::InvalidArgument;
// an accepted one holds tags with finite, positive sizes, finite positions and
// a rotation matrix (orthonormal to 1e-9).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <zynqtag/error.hpp>
#include <zynqtag/pose.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const zt::Bundle b = zt::parse_bundle(text, "fuzz.bundle");
        if (b.tags.empty())
            std::abort();
        for (const zt::BundleTag& t : b.tags) {
            if (!(t.size > 0) || !std::isfinite(t.size) || t.id < 0 || t.family.empty())
                std::abort();
            for (double v : t.pose.t)
                if (!std::isfinite(v))
                    std::abort();
            const auto& R = t.pose.R;
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) {
                    double d = 0;
                    for (int k = 0; k < 3; ++k)
                        d += R[static_cast<std::size_t>(3 * k + i)] *
                             R[static_cast<std::size_t>(3 * k + j)];
                    if (!(std::fabs(d - (i == j)) < 1e-9))
                        std::abort();
                }
            if (b.find(t.family, t.id) != &t)
                std::abort();
        }
    } catch (const zt::InvalidArgument&) {
    }
    return 0;
}
