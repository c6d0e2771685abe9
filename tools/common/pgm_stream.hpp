// A stream of binary PGM (P5) frames, one after the other, as
// `ffmpeg -f image2pipe -c:v pgm -` or `gst-launch-1.0 ... ! pnmenc ! fdsink`
// write them: zynqtag-detect's `-` input.
#pragma once

#include <cctype>
#include <cstdio>
#include <string>

#include <opencv2/core.hpp>

#include <zynqtag/error.hpp>

namespace zt::tools {

class PgmStream {
  public:
    PgmStream(std::FILE* f, std::string name) : f_(f), name_(std::move(name)) {}

    // The next frame into `gray` (8-bit; 16-bit PGM is scaled to 8 bits).
    // False at the end of the stream; throws IoError on a damaged frame.
    bool next(cv::Mat& gray) {
        int c = std::fgetc(f_);
        while (c != EOF && std::isspace(c))
            c = std::fgetc(f_);
        if (c == EOF)
            return false;
        const std::string where = name_ + ": frame " + std::to_string(frame_);
        if (c != 'P' || std::fgetc(f_) != '5')
            throw IoError(where + ": not a binary PGM (P5) frame");
        const long w = number(where), h = number(where), maxval = number(where);
        if (w <= 0 || h <= 0 || w > 65535 || h > 65535 || maxval <= 0 || maxval > 65535)
            throw IoError(where + ": bad PGM header (" + std::to_string(w) + "x" +
                          std::to_string(h) + ", maxval " + std::to_string(maxval) + ")");
        const bool wide = maxval > 255;
        cv::Mat m(static_cast<int>(h), static_cast<int>(w), wide ? CV_16UC1 : CV_8UC1);
        const std::size_t bytes = m.total() * m.elemSize();
        if (std::fread(m.data, 1, bytes, f_) != bytes)
            throw IoError(where + ": truncated (" + std::to_string(w) + "x" + std::to_string(h) +
                          " PGM)");
        if (wide) {  // big endian samples
            for (std::size_t i = 0; i < m.total(); ++i) {
                uint8_t* p = m.data + 2 * i;
                std::swap(p[0], p[1]);
            }
            m.convertTo(gray, CV_8U, 255.0 / maxval);
        } else if (maxval != 255) {
            m.convertTo(gray, CV_8U, 255.0 / maxval);
        } else {
            gray = m;
        }
        ++frame_;
        return true;
    }

  private:
    // A header number after whitespace and comments; consumes the one
    // whitespace byte after it.
    long number(const std::string& where) {
        int c = std::fgetc(f_);
        while (c != EOF && (std::isspace(c) || c == '#')) {
            if (c == '#')
                while (c != EOF && c != '\n')
                    c = std::fgetc(f_);
            c = std::fgetc(f_);
        }
        long v = 0;
        int digits = 0;
        while (c != EOF && std::isdigit(c)) {
            v = v * 10 + (c - '0');
            if (++digits > 7)
                throw IoError(where + ": bad PGM header");
            c = std::fgetc(f_);
        }
        if (digits == 0 || (c != EOF && !std::isspace(c)))
            throw IoError(where + ": bad PGM header");
        return v;
    }

    std::FILE* f_;
    std::string name_;
    long frame_ = 0;
};

}  // namespace zt::tools
