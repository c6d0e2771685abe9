// The --bundle option of zynqtag-detect and zynqtag-track: a bundle layout
// file, or an apriltag_ros tags.yaml with FILE:NAME picking one of its bundles.
#pragma once

#include <CLI/CLI.hpp>

#include <zynqtag/pose.hpp>

#include <string>
#include <utility>
#include <vector>

namespace zt::tools {

struct BundleArg {
    std::string file;  // FILE of FILE[:NAME]
    Bundle bundle;
    std::vector<std::pair<int, double>> standalone;  // a tags.yaml's standalone tags: id, size
};

// FILE or FILE:NAME -> the file and the bundle name ("" for the file's only
// bundle). A path that exists as given is a file, colons and all.
std::pair<std::string, std::string> split_bundle_arg(const std::string& arg);

// Reads FILE[:NAME]; a tags.yaml names no family, so its tags get `family`.
// Throws zt::IoError (the file) or zt::InvalidArgument (its content, the name).
BundleArg read_bundle_arg(const std::string& arg, const std::string& family);

// A CLI11 validator: the FILE of FILE[:NAME] exists.
CLI::Validator bundle_file();

}  // namespace zt::tools
