// Tag families copied from libapriltag's generated tables (tag36h11.c, ...).
#include <zynqtag/error.hpp>
#include <zynqtag/family.hpp>

#include <mutex>

extern "C" {
#include <apriltag.h>
#include <tag16h5.h>
#include <tag25h9.h>
#include <tag36h10.h>
#include <tag36h11.h>
#include <tagCircle21h7.h>
#include <tagCircle49h12.h>
#include <tagCustom48h12.h>
#include <tagStandard41h12.h>
#include <tagStandard52h13.h>
}

namespace zt {
namespace {

struct Entry {
    const char* name;
    apriltag_family_t* (*create)();
};

const Entry kFamilies[] = {
    {"tag36h11", tag36h11_create},
    {"tag36h10", tag36h10_create},
    {"tag25h9", tag25h9_create},
    {"tag16h5", tag16h5_create},
    {"tagCircle21h7", tagCircle21h7_create},
    {"tagCircle49h12", tagCircle49h12_create},
    {"tagStandard41h12", tagStandard41h12_create},
    {"tagStandard52h13", tagStandard52h13_create},
    {"tagCustom48h12", tagCustom48h12_create},
};

}  // namespace

const std::vector<std::string>& family_names() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> v;
        for (const Entry& e : kFamilies)
            v.emplace_back(e.name);
        return v;
    }();
    return names;
}

apriltag_family* apriltag_family_of(const std::string& name) {
    static std::mutex mu;
    static apriltag_family_t* made[sizeof kFamilies / sizeof kFamilies[0]] = {};
    for (size_t i = 0; i < sizeof kFamilies / sizeof kFamilies[0]; i++) {
        if (name != kFamilies[i].name)
            continue;
        std::lock_guard<std::mutex> lock(mu);
        if (made[i] == nullptr) {
            made[i] = kFamilies[i].create();
            if (made[i] == nullptr)
                throw Error("libapriltag: " + name + "_create failed");
        }
        return made[i];
    }
    std::string known;
    for (const Entry& e : kFamilies)
        known += std::string(known.empty() ? "" : ", ") + e.name;
    throw InvalidArgument("unknown tag family '" + name + "' (known: " + known + ")");
}

TagFamily load_family(const std::string& name) {
    const apriltag_family_t* f = apriltag_family_of(name);
    TagFamily t;
    t.name = name;
    t.nbits = static_cast<int>(f->nbits);
    t.min_hamming = static_cast<int>(f->h);
    t.width_at_border = f->width_at_border;
    t.total_width = f->total_width;
    t.reversed_border = f->reversed_border;
    t.codes.assign(f->codes, f->codes + f->ncodes);
    t.bit_x.resize(f->nbits);
    t.bit_y.resize(f->nbits);
    for (uint32_t i = 0; i < f->nbits; i++) {
        // stored as uint32_t; cells outside the border are negative
        t.bit_x[i] = static_cast<int>(static_cast<int32_t>(f->bit_x[i]));
        t.bit_y[i] = static_cast<int>(static_cast<int32_t>(f->bit_y[i]));
    }
    return t;
}

}  // namespace zt
