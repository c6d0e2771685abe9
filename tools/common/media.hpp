// Reading pictures and videos for the command-line programs, with one clear
// message per unreadable file instead of OpenCV's, libpng's and FFmpeg's own
// lines: the file's first bytes say what it is before any decoder sees it.
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace zt::tools {

// Silences OpenCV's logging (its videoio backends report every probe).
// Call first in main().
void quiet_opencv();

// The picture format of the file from its magic bytes: "PNG", "JPEG", "GIF",
// "BMP", "TIFF", "WebP", "PGM", "PPM", "PBM", "PNM"... or "" when it is not a
// picture OpenCV reads. Throws IoError when the file cannot be opened.
std::string picture_format(const std::string& path);

// The file as 8-bit gray. Throws IoError naming the file: missing, not
// readable, "a corrupt or truncated PNG", "not a picture".
cv::Mat read_gray_picture(const std::string& path);

// mkdir -p. Throws IoError naming the directory.
void make_dirs(const std::string& dir);

// While alive, stderr (fd 2) goes to /dev/null: decoders that print through
// their own handlers (libpng, FFmpeg) around one call. Not for threads that
// report errors meanwhile.
class StderrSilencer {
  public:
    StderrSilencer();
    ~StderrSilencer();
    StderrSilencer(const StderrSilencer&) = delete;
    StderrSilencer& operator=(const StderrSilencer&) = delete;

  private:
    int saved_ = -1;
};

}  // namespace zt::tools
