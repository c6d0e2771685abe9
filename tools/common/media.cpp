#include "media.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>

#include <zynqtag/error.hpp>

namespace zt::tools {

void quiet_opencv() {
    // The programs name the videoio backend of each input (CAP_FFMPEG for a
    // file, CAP_GSTREAMER for a pipeline, CAP_IMAGES for a sequence), so no
    // other backend probes a file; OPENCV_VIDEOIO_PRIORITY_GSTREAMER=0 would
    // disable GStreamer for pipelines too.
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
}

std::string picture_format(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f)
        throw IoError(path + ": " + std::strerror(errno), errno);
    unsigned char b[16] = {};
    f.read(reinterpret_cast<char*>(b), sizeof b);
    const auto n = f.gcount();
    auto is = [&](const char* magic, std::size_t len, std::size_t at = 0) {
        return static_cast<std::size_t>(n) >= at + len && std::memcmp(b + at, magic, len) == 0;
    };
    if (is("\x89PNG\r\n\x1a\n", 8))
        return "PNG";
    if (is("\xff\xd8\xff", 3))
        return "JPEG";
    if (is("GIF87a", 6) || is("GIF89a", 6))
        return "GIF";
    if (is("BM", 2))
        return "BMP";
    if (is("II*\0", 4) || is("MM\0*", 4))
        return "TIFF";
    if (is("RIFF", 4) && is("WEBP", 4, 8))
        return "WebP";
    if (is("\0\0\0\x0cjP  ", 8))
        return "JPEG 2000";
    if (n >= 3 && b[0] == 'P' && b[1] >= '1' && b[1] <= '7' &&
        (b[2] == '\n' || b[2] == ' ' || b[2] == '\r' || b[2] == '\t')) {
        static const char* kNames[] = {"PBM", "PGM", "PPM", "PBM", "PGM", "PPM", "PAM"};
        return kNames[b[1] - '1'];
    }
    if (is("#?RADIANCE", 10) || is("#?RGBE", 6))
        return "HDR";
    if (is("v/1\x01", 4))
        return "OpenEXR";
    return "";
}

cv::Mat read_gray_picture(const std::string& path) {
    struct stat st;
    if (::stat(path.c_str(), &st) != 0)
        throw IoError(path + ": " + std::strerror(errno), errno);
    if (S_ISDIR(st.st_mode))
        throw IoError(path + ": is a directory", EISDIR);
    const std::string fmt = picture_format(path);
    if (fmt.empty())
        throw IoError(path + ": not a picture (unknown file format)");
    cv::Mat m;
    {
        StderrSilencer quiet;  // libpng and libjpeg print their own errors
        try {
            m = cv::imread(path, cv::IMREAD_GRAYSCALE);
        } catch (const cv::Exception&) {
            m.release();
        }
    }
    if (m.empty())
        throw IoError(path + ": a corrupt or truncated " + fmt + " file (cannot be decoded)");
    return m;
}

void make_dirs(const std::string& dir) {
    if (dir.empty())
        return;
    std::string part;
    std::size_t pos = 0;
    while (pos != std::string::npos) {
        pos = dir.find('/', pos + 1);
        part = dir.substr(0, pos);
        if (part.empty())
            continue;
        if (::mkdir(part.c_str(), 0777) != 0 && errno != EEXIST)
            throw IoError(part + ": cannot create the directory: " + std::strerror(errno), errno);
    }
    struct stat st;
    if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
        throw IoError(dir + ": not a directory", ENOTDIR);
}

StderrSilencer::StderrSilencer() {
    std::fflush(stderr);
    saved_ = ::dup(STDERR_FILENO);
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ >= 0 && null >= 0)
        ::dup2(null, STDERR_FILENO);
    if (null >= 0)
        ::close(null);
}

StderrSilencer::~StderrSilencer() {
    if (saved_ >= 0) {
        std::fflush(stderr);
        ::dup2(saved_, STDERR_FILENO);
        ::close(saved_);
    }
}

}  // namespace zt::tools
