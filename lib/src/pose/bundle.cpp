// Tag bundles: a layout file of tags on one rigid body, one pose from all of
// the corners seen (see pose.hpp).
#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "zynqtag/error.hpp"
#include "zynqtag/pose.hpp"

namespace zt {

const BundleTag* Bundle::find(const std::string& family, int id) const {
    for (const auto& t : tags)
        if (t.id == id && t.family == family)
            return &t;
    return nullptr;
}

Bundle parse_bundle(const std::string& text, const std::string& name) {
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
            throw InvalidArgument(where + ": expected FAMILY ID SIZE X Y Z [RX RY RZ]");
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

Bundle read_bundle(const std::string& path) {
    std::ifstream f(path);
    if (!f)
        throw IoError(path + ": cannot open bundle layout");
    std::ostringstream ss;
    ss << f.rdbuf();
    return parse_bundle(ss.str(), path);
}

PoseResult estimate_bundle_pose(const Bundle& bundle, const std::vector<BundleObservation>& seen,
                                const CameraModel& cam, const PoseOptions& opt, int* used) {
    std::vector<Vec3> obj;
    std::vector<Vec2> img;
    std::vector<std::vector<int>> groups;
    for (const auto& s : seen) {
        const BundleTag* t = bundle.find(s.family, s.id);
        if (!t)
            continue;
        std::vector<int> g;
        const auto corners = tag_object_corners(t->size);
        for (int k = 0; k < 4; ++k) {
            const auto& c = corners[static_cast<std::size_t>(k)];
            Vec3 X;
            for (int r = 0; r < 3; ++r)
                X[static_cast<std::size_t>(r)] =
                    t->pose.R[static_cast<std::size_t>(3 * r)] * c[0] +
                    t->pose.R[static_cast<std::size_t>(3 * r + 1)] * c[1] +
                    t->pose.t[static_cast<std::size_t>(r)];
            g.push_back(static_cast<int>(obj.size()));
            obj.push_back(X);
            img.push_back(s.corners[static_cast<std::size_t>(k)]);
        }
        groups.push_back(g);
    }
    if (used)
        *used = static_cast<int>(groups.size());
    if (groups.empty())
        throw InvalidArgument("bundle pose: none of the detected tags is in the bundle");
    return estimate_pose(obj, img, cam, opt, groups);
}

}  // namespace zt
