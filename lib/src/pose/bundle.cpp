// Tag bundles: a layout file of tags on one rigid body, one pose from all of
// the corners seen (see pose.hpp).
#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <string>

#include "pose_work.hpp"
#include "zynqtag/error.hpp"
#include "zynqtag/pose.hpp"

namespace zt {

const BundleTag* Bundle::find(const std::string& family, int id) const {
    for (const auto& t : tags)
        if (t.id == id && t.family == family)
            return &t;
    return nullptr;
}

const BundleTag* Bundle::find(const char* family, int id) const {
    for (const auto& t : tags)
        if (t.id == id && t.family == family)
            return &t;
    return nullptr;
}

namespace {

// The text of a top-level key's value: from after "key:" to the next
// unindented key (or the end).
bool top_level_section(const std::string& text, const std::string& key, std::string& out) {
    std::istringstream in(text);
    std::string line;
    bool inside = false;
    out.clear();
    while (std::getline(in, line)) {
        const bool top = !line.empty() && !std::isspace(static_cast<unsigned char>(line[0])) &&
                         line[0] != ']' && line[0] != '}' && line[0] != '-' && line[0] != '[' &&
                         line[0] != '{';
        if (inside && top)
            break;
        if (inside) {
            out += line + "\n";
        } else if (top && line.compare(0, key.size(), key) == 0 &&
                   line.find(':', key.size()) != std::string::npos &&
                   line.substr(key.size(), line.find(':', key.size()) - key.size())
                           .find_first_not_of(" \t") == std::string::npos) {
            inside = true;
            out = line.substr(line.find(':', key.size()) + 1) + "\n";
        }
    }
    return inside;
}

// key: number pairs of one item.
std::vector<std::pair<std::string, double>> numbers_of(const std::string& item,
                                                       const std::string& where) {
    static const std::regex kv(R"(([A-Za-z_]+)\s*:\s*([^,}\s\]]+))");
    std::vector<std::pair<std::string, double>> out;
    for (auto it = std::sregex_iterator(item.begin(), item.end(), kv); it != std::sregex_iterator();
         ++it) {
        const std::string k = (*it)[1], v = (*it)[2];
        if (k == "name")
            continue;
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        if (*end != '\0' || !std::isfinite(x))
            throw InvalidArgument(where + ": " + k + ": '" + v + "' is not a number");
        out.emplace_back(k, x);
    }
    return out;
}

// The items of a list of mappings, each starting at its "id:" key.
std::vector<std::string> items_by_id(const std::string& text) {
    static const std::regex id_key(R"((^|[\s{,\-])id\s*:)");
    std::vector<std::size_t> starts;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), id_key);
         it != std::sregex_iterator(); ++it)
        starts.push_back(static_cast<std::size_t>(it->position(0) + it->length(1)));
    std::vector<std::string> items;
    for (std::size_t i = 0; i < starts.size(); ++i)
        items.push_back(text.substr(
            starts[i], (i + 1 < starts.size() ? starts[i + 1] : text.size()) - starts[i]));
    return items;
}

int id_of(double v, const std::string& where) {
    if (v != std::floor(v) || v < 0 || v > 1e6)
        throw InvalidArgument(where + ": the id must be a non-negative integer");
    return static_cast<int>(v);
}

}  // namespace

bool is_apriltag_ros_tags(const std::string& text) {
    std::string s;
    return top_level_section(text, "tag_bundles", s) ||
           top_level_section(text, "standalone_tags", s);
}

AprilTagRosTags parse_apriltag_ros_tags(const std::string& raw, const std::string& name,
                                        const std::string& family) {
    // comments off, line by line
    std::string text;
    {
        std::istringstream in(raw);
        std::string line;
        while (std::getline(in, line)) {
            const std::size_t hash = line.find('#');
            if (hash != std::string::npos)
                line.resize(hash);
            text += line + "\n";
        }
    }
    AprilTagRosTags out;
    std::string sec;
    if (top_level_section(text, "standalone_tags", sec)) {
        for (const std::string& item : items_by_id(sec)) {
            const std::string where = name + ": standalone_tags";
            double id = -1, size = 0;
            for (const auto& [k, v] : numbers_of(item, where)) {
                if (k == "id")
                    id = v;
                else if (k == "size")
                    size = v;
            }
            if (!(size > 0))
                throw InvalidArgument(where + ": tag " + std::to_string(static_cast<long>(id)) +
                                      " needs a positive size");
            out.standalone.emplace_back(id_of(id, where), size);
        }
    }
    if (top_level_section(text, "tag_bundles", sec)) {
        static const std::regex name_key(R"(name\s*:\s*['"]?([^'",}\s]+)['"]?)");
        std::vector<std::pair<std::size_t, std::string>> names;
        for (auto it = std::sregex_iterator(sec.begin(), sec.end(), name_key);
             it != std::sregex_iterator(); ++it)
            names.emplace_back(static_cast<std::size_t>(it->position(0)), (*it)[1]);
        for (std::size_t i = 0; i < names.size(); ++i) {
            const std::size_t end = i + 1 < names.size() ? names[i + 1].first : sec.size();
            const std::string body = sec.substr(names[i].first, end - names[i].first);
            const std::string where = name + ": bundle '" + names[i].second + "'";
            const std::size_t layout = body.find("layout");
            if (layout == std::string::npos)
                throw InvalidArgument(where + ": no layout");
            Bundle b;
            for (const std::string& item : items_by_id(body.substr(layout))) {
                double v[9] = {-1, 0, 0, 0, 0, 1, 0, 0, 0};  // id size x y z qw qx qy qz
                static const char* keys[9] = {"id", "size", "x", "y", "z", "qw", "qx", "qy", "qz"};
                for (const auto& [k, x] : numbers_of(item, where))
                    for (int j = 0; j < 9; ++j)
                        if (k == keys[j])
                            v[j] = x;
                BundleTag t;
                t.family = family;
                t.id = id_of(v[0], where);
                t.size = v[1];
                if (!(t.size > 0))
                    throw InvalidArgument(where + ": tag " + std::to_string(t.id) +
                                          " needs a positive size");
                Eigen::Quaterniond q(v[5], v[6], v[7], v[8]);
                if (!(q.norm() > 1e-9))
                    throw InvalidArgument(where + ": tag " + std::to_string(t.id) +
                                          ": the quaternion (qw, qx, qy, qz) is zero");
                const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
                for (int r = 0; r < 3; ++r)
                    for (int c = 0; c < 3; ++c)
                        t.pose.R[static_cast<std::size_t>(3 * r + c)] = R(r, c);
                t.pose.t = {v[2], v[3], v[4]};
                if (b.find(t.family, t.id))
                    throw InvalidArgument(where + ": id " + std::to_string(t.id) +
                                          " is listed twice");
                b.tags.push_back(t);
            }
            if (b.tags.empty())
                throw InvalidArgument(where + ": the layout lists no tags");
            out.bundles.emplace_back(names[i].second, std::move(b));
        }
    }
    return out;
}

Bundle parse_bundle(const std::string& text, const std::string& name,
                    const std::string& bundle_name, const std::string& family) {
    if (is_apriltag_ros_tags(text)) {
        AprilTagRosTags t = parse_apriltag_ros_tags(text, name, family);
        std::string names;
        for (auto& [n, b] : t.bundles) {
            if (n == bundle_name || (bundle_name.empty() && t.bundles.size() == 1))
                return std::move(b);
            names += (names.empty() ? "" : ", ") + n;
        }
        if (t.bundles.empty())
            throw InvalidArgument(name + ": the tags.yaml has no tag_bundles");
        if (bundle_name.empty())
            throw InvalidArgument(name + ": " + std::to_string(t.bundles.size()) + " bundles (" +
                                  names + "): choose one with FILE:NAME");
        throw InvalidArgument(name + ": no bundle named '" + bundle_name + "' (" + names + ")");
    }
    if (!bundle_name.empty())
        throw InvalidArgument(name + ": a layout file holds one bundle; '" + bundle_name +
                              "' names one of an apriltag_ros tags.yaml");
    Bundle b;
    std::istringstream in(text);
    std::string line;
    int lineno = 0;
    while (std::getline(in, line)) {
        ++lineno;
        const std::size_t hash = line.find('#');
        if (hash != std::string::npos)
            line.resize(hash);
        std::istringstream ls(line);
        std::vector<std::string> tok;
        std::string w;
        while (ls >> w)
            tok.push_back(w);
        if (tok.empty())
            continue;
        const std::string where = name + ":" + std::to_string(lineno);
        if (tok.size() != 6 && tok.size() != 9)
            throw InvalidArgument(where +
                                  ": expected FAMILY ID SIZE X Y Z [RX RY RZ] (or an "
                                  "apriltag_ros tags.yaml with tag_bundles)");
        std::vector<double> v;
        for (std::size_t i = 1; i < tok.size(); ++i) {
            char* end = nullptr;
            const double x = std::strtod(tok[i].c_str(), &end);
            if (*end != '\0' || !std::isfinite(x))
                throw InvalidArgument(where + ": '" + tok[i] + "' is not a number");
            v.push_back(x);
        }
        BundleTag t;
        t.family = tok[0];
        if (v[0] != std::floor(v[0]) || v[0] < 0 || v[0] > std::numeric_limits<int>::max())
            throw InvalidArgument(where + ": the id must be a non-negative integer");
        t.id = static_cast<int>(v[0]);
        t.size = v[1];
        if (!(t.size > 0))
            throw InvalidArgument(where + ": tag size must be positive");
        Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
        if (v.size() == 8) {
            const Eigen::Vector3d w3(v[5], v[6], v[7]);
            // stableNorm: no overflow to inf for huge (but finite) components
            const double th = w3.stableNorm() * 3.14159265358979323846 / 180.0;
            if (th > 0)
                R = Eigen::AngleAxisd(th, w3.normalized()).toRotationMatrix();
        }
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                t.pose.R[static_cast<std::size_t>(3 * r + c)] = R(r, c);
        t.pose.t = {v[2], v[3], v[4]};
        if (b.find(t.family, t.id))
            throw InvalidArgument(where + ": " + t.family + " id " + std::to_string(t.id) +
                                  " is listed twice");
        b.tags.push_back(t);
    }
    if (b.tags.empty())
        throw InvalidArgument(name + ": the bundle lists no tags");
    return b;
}

Bundle read_bundle(const std::string& path, const std::string& bundle_name,
                   const std::string& family) {
    std::ifstream f(path);
    if (!f)
        throw IoError(path + ": cannot open bundle layout");
    std::ostringstream ss;
    ss << f.rdbuf();
    return parse_bundle(ss.str(), path, bundle_name, family);
}

bool try_estimate_bundle_pose(const Bundle& bundle, const BundleObservation* seen, std::size_t n,
                              const CameraModel& cam, const PoseOptions& opt, PoseResult& out,
                              int* used, const char** why) {
    pose_detail::Work& w = pose_detail::thread_work();
    if (why)
        *why = w.failure.text;
    auto& obj = w.obj;
    auto& img = w.img;
    obj.clear();
    img.clear();
    w.group_index.clear();
    w.group_end.clear();
    for (const BundleObservation* s = seen; s != seen + n; ++s) {
        const BundleTag* t = bundle.find(s->family, s->id);
        if (!t)
            continue;
        const auto corners = tag_object_corners(t->size);
        for (int k = 0; k < 4; ++k) {
            const auto& c = corners[static_cast<std::size_t>(k)];
            Vec3 X;
            for (int r = 0; r < 3; ++r)
                X[static_cast<std::size_t>(r)] =
                    t->pose.R[static_cast<std::size_t>(3 * r)] * c[0] +
                    t->pose.R[static_cast<std::size_t>(3 * r + 1)] * c[1] +
                    t->pose.t[static_cast<std::size_t>(r)];
            w.group_index.push_back(static_cast<int>(obj.size()));
            obj.push_back(X);
            img.push_back(s->corners[static_cast<std::size_t>(k)]);
        }
        w.group_end.push_back(w.group_index.size());
    }
    if (used)
        *used = static_cast<int>(w.group_end.size());
    if (w.group_end.empty()) {
        w.failure.set("bundle pose: none of the detected tags is in the bundle");
        return false;
    }
    return pose_detail::solve(obj.data(), img.data(), obj.size(), w.group_index.data(),
                              w.group_end.data(), w.group_end.size(), cam, opt, w, out, w.failure);
}

PoseResult estimate_bundle_pose(const Bundle& bundle, const std::vector<BundleObservation>& seen,
                                const CameraModel& cam, const PoseOptions& opt, int* used) {
    PoseResult out;
    const char* why = nullptr;
    if (!try_estimate_bundle_pose(bundle, seen.data(), seen.size(), cam, opt, out, used, &why))
        throw InvalidArgument(why);
    return out;
}

}  // namespace zt
