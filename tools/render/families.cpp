#include "families.hpp"

#include <algorithm>

#include "render.hpp"
#include "zynqtag/family.hpp"

namespace zt::render {

// The library's family objects (one table of libapriltag's families, created
// once, kept for the process), so renderer and detector share them.
apriltag_family_t* family(const std::string& name) {
    return zt::apriltag_family_of(name);
}

FamilyInfo family_info(const std::string& name) {
    const apriltag_family_t* f = family(name);
    FamilyInfo i;
    i.ncodes = static_cast<int>(f->ncodes);
    i.width_at_border = f->width_at_border;
    i.total_width = f->total_width;
    i.reversed_border = f->reversed_border;
    return i;
}

std::vector<std::string> family_names() {
    std::vector<std::string> v = zt::family_names();
    std::sort(v.begin(), v.end());  // the renderer lists them by name
    return v;
}

}  // namespace zt::render
