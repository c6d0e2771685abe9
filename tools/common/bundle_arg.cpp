#include "bundle_arg.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <tuple>

#include <zynqtag/error.hpp>

namespace zt::tools {

std::pair<std::string, std::string> split_bundle_arg(const std::string& arg) {
    const std::size_t colon = arg.rfind(':');
    struct stat st;
    if (colon == std::string::npos || ::stat(arg.c_str(), &st) == 0)
        return {arg, ""};
    return {arg.substr(0, colon), arg.substr(colon + 1)};
}

BundleArg read_bundle_arg(const std::string& arg, const std::string& family) {
    BundleArg b;
    std::string name;
    std::tie(b.file, name) = split_bundle_arg(arg);
    std::ifstream f(b.file);
    if (!f)
        throw IoError(b.file + ": cannot open bundle layout: " + std::strerror(errno), errno);
    std::ostringstream ss;
    ss << f.rdbuf();
    const std::string text = ss.str();
    b.bundle = parse_bundle(text, b.file, name, family);
    if (is_apriltag_ros_tags(text))
        b.standalone = parse_apriltag_ros_tags(text, b.file, family).standalone;
    return b;
}

CLI::Validator bundle_file() {
    return CLI::Validator(
        [](std::string& v) -> std::string {
            const std::string file = split_bundle_arg(v).first;
            struct stat st;
            if (::stat(file.c_str(), &st) != 0)
                return "'" + file + "': " + std::strerror(errno);
            if (!S_ISREG(st.st_mode))
                return "'" + file + "': not a file";
            return {};
        },
        "FILE[:NAME]");
}

}  // namespace zt::tools
