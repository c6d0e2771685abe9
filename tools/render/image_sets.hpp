// The image sets that measure detection on what cameras produce: the real
// camera frames in ../shared/real (docs in their README.md) and rendered sets
// with the degradations of real cameras (deterministic: fixed seeds). Shared by
// `zynqtag-bench real` and the rate tests (tests/detect), so both judge a
// detection by the same rules:
//   - two detections are the same tag when they have the same id and their
//     centres are closer than a quarter of the tag's side (at least 3 px);
//   - a detection is false when its id is outside the set's valid ids (real
//     frames: the field's ids), when it corrected more bits than the set
//     allows (tag16h5: none), or, on rendered frames, when it matches no
//     rendered tag by id and position.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "render.hpp"
#include "zynqtag/image.hpp"

namespace zt::sets {

struct Frame {
    std::string name;  // file name, or the set's name and frame number
    Image<uint8_t> image;
    std::vector<render::TagTruth> truth;  // rendered frames only
};

struct ImageSet {
    std::string name;    // "2024", "render-hd", ... or the path given
    std::string family;  // one family per set
    std::string what;    // one line for people
    bool rendered = false;
    // A detection with more corrected bits is false (tag16h5: 0; with 2 corrected
    // bits libapriltag decodes clutter as tag16h5 with valid ids, docs/detector.md).
    int max_hamming = 3;
    // Valid ids: inclusive ranges; any_id: every id of the family.
    bool any_id = true;
    std::vector<std::pair<int, int>> valid;
    std::vector<Frame> frames;

    bool valid_id(int id) const;
};

// The folder of real frames the build was configured with
// (${PROJECT_SOURCE_DIR}/../shared/real).
std::string default_real_dir();

// The built-in sets, real ones first.
std::vector<std::string> real_set_names();
std::vector<std::string> rendered_set_names();

// A built-in set by name (real sets read from real_dir). Throws IoError when
// files are missing, InvalidArgument for an unknown name.
ImageSet load_set(const std::string& name, const std::string& real_dir);

// Image files (or every image in a folder) as one set of `family`, valid ids
// from a list such as "1-16" or "0-6,24-30" (empty: any id).
ImageSet load_files(const std::string& path, const std::string& family, const std::string& ids);

// The negative set: real photos and textures without tags, fetched from Debian
// packages by tests/detect/fetch_negatives.sh into default_negatives_dir()
// (the build folder's negatives/). Every image in gray, at most 2048 px a side
// (larger ones scaled down), and three variants of each (turned a quarter,
// inverted, half size), so the textures meet the detector at more angles,
// polarities and scales.
// Throws IoError when the folder is missing or empty.
std::string default_negatives_dir();
ImageSet load_negatives(const std::string& dir);

// A detection reduced to what the comparison needs.
struct Tag {
    int id = 0;
    double center[2] = {0, 0};
    double side = 0;    // mean side length, pixels
    int hamming = 0;    // bits corrected
    double margin = 0;  // decision margin
};
Tag tag_of(int id, const double (*corners)[2], const double* center);
bool same_tag(const Tag& a, const Tag& b);
bool contains(const std::vector<Tag>& v, const Tag& t);

// A detection of a set's frame is a tag (not false): valid id and, on a
// rendered frame, a rendered tag there.
bool is_true(const ImageSet& set, const Frame& f, const Tag& t);

}  // namespace zt::sets
