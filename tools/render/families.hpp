// libapriltag's families by name, created once and kept for the process.
#pragma once

#include <string>
#include <vector>

extern "C" {
#include <apriltag/apriltag.h>
}

namespace zt::render {

// The family named `name` (e.g. "tag36h11"); throws zt::InvalidArgument for
// an unknown name. The object lives until the process exits.
apriltag_family_t* family(const std::string& name);

}  // namespace zt::render
