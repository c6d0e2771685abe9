#include "families.hpp"

#include <map>
#include <memory>
#include <mutex>

extern "C" {
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>
}

#include "render.hpp"
#include "zynqtag/error.hpp"

namespace zt::render {
namespace {

struct Entry {
    const char* name;
    apriltag_family_t* (*create)();
    void (*destroy)(apriltag_family_t*);
};

const Entry kFamilies[] = {
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag36h10", tag36h10_create, tag36h10_destroy},
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
    {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
    {"tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
    {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
};

struct Destroy {
    void (*fn)(apriltag_family_t*);
    void operator()(apriltag_family_t* f) const { fn(f); }
};

}  // namespace

apriltag_family_t* family(const std::string& name) {
    static std::mutex mu;
    static std::map<std::string, std::unique_ptr<apriltag_family_t, Destroy>> made;
    std::lock_guard<std::mutex> lock(mu);
    auto it = made.find(name);
    if (it != made.end())
        return it->second.get();
    for (const Entry& e : kFamilies) {
        if (name == e.name) {
            auto p = std::unique_ptr<apriltag_family_t, Destroy>(e.create(), Destroy{e.destroy});
            apriltag_family_t* f = p.get();
            made.emplace(name, std::move(p));
            return f;
        }
    }
    std::string known;
    for (const Entry& e : kFamilies)
        known += std::string(known.empty() ? "" : ", ") + e.name;
    throw InvalidArgument("unknown tag family '" + name + "' (known: " + known + ")");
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
    std::vector<std::string> v;
    for (const Entry& e : kFamilies)
        v.push_back(e.name);
    return v;
}

}  // namespace zt::render
