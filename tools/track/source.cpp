#include "source.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <linux/videodev2.h>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

#include <zynqtag/error.hpp>

#ifdef ZT_TRACK_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#endif

namespace zt::track {

int64_t monotonic_us() {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

uint32_t fourcc_from_string(const std::string& s) {
    if (s == "auto" || s.empty())
        return 0;
    if (s == "GREY")
        return V4L2_PIX_FMT_GREY;
    if (s == "YUYV")
        return V4L2_PIX_FMT_YUYV;
    if (s == "NV12")
        return V4L2_PIX_FMT_NV12;
    if (s == "NV12M")
        return V4L2_PIX_FMT_NV12M;
    if (s == "MJPEG" || s == "MJPG")
        return V4L2_PIX_FMT_MJPEG;
    if (s == "JPEG")
        return V4L2_PIX_FMT_JPEG;
    throw InvalidArgument("pixel format '" + s +
                          "': expected auto, GREY, YUYV, NV12, NV12M, MJPEG or JPEG");
}

namespace {

// ---- camera -----------------------------------------------------------------

class CameraSource final : public Source {
  public:
    explicit CameraSource(const SourceConfig& c) : cfg_(c) { try_open(true); }

    Next next(Frame& f, int timeout_ms) override {
        if (lost_unreported_) {
            lost_unreported_ = false;
            return Next::Lost;
        }
        retired_.reset();  // the caller has drained what read its buffers
        if (!cap_) {
            if (monotonic_us() < retry_us_) {
                sleep_ms(std::min<int64_t>(timeout_ms, (retry_us_ - monotonic_us()) / 1000 + 1));
                return Next::Timeout;
            }
            if (!try_open(false))
                return Next::Timeout;
        }
        try {
            // newer frames waiting: the newest, the older given back
            // undecoded (counted)
            uint64_t skipped = 0;
            auto cf = cap_->dequeue_newest(timeout_ms, &skipped);
            note_corrupt();
            if (!cf)
                return Next::Timeout;
            count(*cf, skipped);
            f.cam = *cf;
            f.gray = cf->luma;
            f.slot = cf->index;
            f.index = static_cast<int64_t>(cf->sequence);
            f.capture_us = capture_time(*cf);
            return Next::Frame;
        } catch (const Error& e) {
            lost(e.what());
            lost_unreported_ = false;
            return Next::Lost;
        }
    }

    bool ready() override {
        if (!cap_)
            return false;
        pollfd p{cap_->poll_fd(), POLLIN, 0};
        return ::poll(&p, 1, 0) > 0 && (p.revents & POLLIN);
    }

    void queue_into(Accelerator& acc, const Frame& f, uint64_t cookie) override {
        cap_->queue_into(acc, f.cam, cookie);
    }

    void release(const Frame& f) override {
        if (!cap_)
            return;
        try {
            cap_->requeue(f.cam);
        } catch (const Error& e) {
            lost(e.what());
        }
    }

    bool live() const override { return true; }
    int width() const override { return cap_ ? cap_->width() : cfg_.width; }
    int height() const override { return cap_ ? cap_->height() : cfg_.height; }
    std::ptrdiff_t accel_stride() const override {
        return cap_ && cap_->zero_copy() ? cap_->luma_stride() : 0;
    }
    std::string description() const override {
        return cap_ ? cap_->description() : cfg_.source + " (not open)";
    }

  private:
    static void sleep_ms(int64_t ms) {
        if (ms <= 0)
            return;
        timespec ts{static_cast<time_t>(ms / 1000), static_cast<long>(ms % 1000) * 1000000};
        nanosleep(&ts, nullptr);
    }

    // The buffer's own timestamp, unless the driver has none or stamps a time
    // that has not come yet (a modelled frame clock running ahead, as vivid's
    // does under emulation): then the dequeue time, said once.
    uint64_t capture_time(const CaptureFrame& cf) {
        const auto now = static_cast<uint64_t>(monotonic_us());
        if (!cf.monotonic)
            return now;
        if (cf.timestamp_us <= now)
            return cf.timestamp_us;
        if (!warned_ahead_)
            std::fprintf(stderr,
                         "zynqtag-track: camera timestamps %.1f ms ahead of the clock: using the "
                         "dequeue time for such frames\n",
                         (cf.timestamp_us - now) / 1e3);
        warned_ahead_ = true;
        return now;
    }

    // The frame, the older ones skipped for it, and the frames the camera
    // skipped (sequence gaps) that were not skipped or refused here.
    void count(const CaptureFrame& cf, uint64_t skipped) {
        frames_in += 1 + skipped;
        const uint64_t gap =
            have_seq_ && cf.sequence > last_seq_ + 1 ? cf.sequence - last_seq_ - 1 : 0;
        const uint64_t known = skipped + corrupt_since_;
        dropped += skipped + (gap > known ? gap - known : 0);
        corrupt_since_ = 0;
        last_seq_ = cf.sequence;
        have_seq_ = true;
    }

    // Frames the camera source could not decode (MJPEG): dropped, with the
    // reason on the first and then at most every 10 s.
    void note_corrupt() {
        const uint64_t n = cap_->corrupt() - corrupt_seen_;
        if (!n)
            return;
        corrupt_seen_ = cap_->corrupt();
        frames_in += n;
        dropped += n;
        corrupt += n;
        corrupt_since_ += n;
        const int64_t now = monotonic_us();
        if (corrupt == n || now - corrupt_said_us_ >= 10000000) {
            std::fprintf(stderr,
                         "zynqtag-track: camera frame dropped, undecodable: %s (%llu so far)\n",
                         cap_->corrupt_reason(), static_cast<unsigned long long>(corrupt));
            corrupt_said_us_ = now;
        }
    }

    bool try_open(bool first) {
        retry_us_ = monotonic_us() + 1000000;
        try {
            CaptureConfig c;
            c.device = cfg_.source;
            c.width = cfg_.width;
            c.height = cfg_.height;
            c.fourcc = cfg_.fourcc;
            c.buffers = cfg_.buffers;
            c.timeout_ms = cfg_.timeout_ms;
            auto cap = std::make_unique<CaptureSource>(c);
            cap->start();
            cap_ = std::move(cap);
            have_seq_ = false;
            corrupt_seen_ = corrupt_since_ = 0;
            if (!noted_ && !cap_->format_note().empty())
                std::fprintf(stderr, "zynqtag-track: %s\n", cap_->format_note().c_str());
            noted_ = true;
            if (!first || failures_)
                std::fprintf(stderr, "zynqtag-track: camera back: %s\n",
                             cap_->description().c_str());
            failures_ = 0;
            return true;
        } catch (const Error& e) {
            if (failures_++ % 10 == 0)
                std::fprintf(stderr, "zynqtag-track: camera %s: %s (retrying every second)\n",
                             cfg_.source.c_str(), e.what());
            return false;
        }
    }

    void lost(const char* why) {
        errors++;
        std::fprintf(stderr, "zynqtag-track: camera failed: %s (reopening)\n", why);
        // Zero-copy frames still queued in the accelerator read this source's
        // buffers: keep them mapped until the caller has seen Lost and
        // drained (the next call to next()).
        retired_ = std::move(cap_);
        lost_unreported_ = true;
        retry_us_ = monotonic_us() + 1000000;
    }

    SourceConfig cfg_;
    std::unique_ptr<CaptureSource> cap_;
    std::unique_ptr<CaptureSource> retired_;  // lost; mapped until the caller drained
    bool lost_unreported_ = false;
    bool warned_ahead_ = false;
    int64_t retry_us_ = 0;
    uint32_t last_seq_ = 0;
    bool have_seq_ = false;
    int failures_ = 0;
    uint64_t corrupt_seen_ = 0;   // cap_->corrupt() already counted
    uint64_t corrupt_since_ = 0;  // refused since the last frame (in its sequence gap)
    int64_t corrupt_said_us_ = 0;
    bool noted_ = false;  // the format choice said (once, not at every reopen)
};

// ---- files --------------------------------------------------------------------

bool ends_with(const std::string& s, const char* suffix) {
    const std::size_t n = std::strlen(suffix);
    if (s.size() < n)
        return false;
    for (std::size_t i = 0; i < n; ++i)
        if (std::tolower(static_cast<unsigned char>(s[s.size() - n + i])) != suffix[i])
            return false;
    return true;
}

bool exists(const char* path) {
    struct stat st;
    return ::stat(path, &st) == 0;
}

// Binary PGM (P5, 8-bit) into img. Throws IoError naming the file and the reason.
void read_pgm(const char* path, Image<uint8_t>& img) {
    const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        throw IoError(std::string(path) + ": " + std::strerror(errno), errno);
    char head[512];
    const ssize_t n = ::read(fd, head, sizeof head);
    auto bad = [&](const char* why) {
        ::close(fd);
        return IoError(std::string(path) + ": " + why);
    };
    if (n < 2 || head[0] != 'P' || head[1] != '5')
        throw bad("not a binary PGM (P5) image");
    long vals[3];
    ssize_t p = 2;
    for (int k = 0; k < 3; ++k) {
        for (;;) {  // whitespace and comments
            while (p < n && std::isspace(static_cast<unsigned char>(head[p])))
                p++;
            if (p < n && head[p] == '#') {
                while (p < n && head[p] != '\n')
                    p++;
                continue;
            }
            break;
        }
        long v = 0;
        int digits = 0;
        while (p < n && head[p] >= '0' && head[p] <= '9' && digits < 9) {
            v = v * 10 + (head[p++] - '0');
            digits++;
        }
        if (!digits)
            throw bad("bad PGM header");
        vals[k] = v;
    }
    if (p >= n || !std::isspace(static_cast<unsigned char>(head[p])))
        throw bad("bad PGM header");
    p++;
    if (vals[2] != 255)
        throw bad("only 8-bit PGM (maxval 255) is read");
    if (vals[0] < 1 || vals[1] < 1 || vals[0] > 16384 || vals[1] > 16384)
        throw bad("image size out of range");
    const int w = static_cast<int>(vals[0]), h = static_cast<int>(vals[1]);
    img.resize(w, h);  // allocates only when the size grows
    off_t off = p;
    for (int y = 0; y < h; ++y) {
        uint8_t* row = img.view().row(y);
        std::size_t got = 0;
        while (got < static_cast<std::size_t>(w)) {
            const ssize_t r = ::pread(fd, row + got, static_cast<std::size_t>(w) - got, off);
            if (r <= 0)
                throw bad("truncated PGM data");
            got += static_cast<std::size_t>(r);
            off += r;
        }
    }
    ::close(fd);
}

class FileSource final : public Source {
  public:
    explicit FileSource(const SourceConfig& c) : cfg_(c) {
        const std::string& s = c.source;
        if (s.find('%') != std::string::npos) {
            pattern_ = true;
            for (index_ = 0; index_ < 2; ++index_)
                if (exists(name_of(index_)))
                    break;
            if (index_ == 2)
                throw IoError(s + ": no file of the sequence (tried indices 0 and 1)");
            first_ = index_;
        } else if (!exists(s.c_str())) {
            throw IoError(s + ": " + std::strerror(ENOENT), ENOENT);
        } else if (!ends_with(s, ".pgm")) {
#ifdef ZT_TRACK_OPENCV
            cv::Mat m = cv::imread(s, cv::IMREAD_GRAYSCALE);
            if (m.empty()) {
                cap_ = std::make_unique<cv::VideoCapture>(s);
                if (!cap_->isOpened())
                    throw IoError(s + ": not an image or video OpenCV can read");
            }
#else
            throw IoError(s + ": this build reads PGM images only (no OpenCV)");
#endif
        }
        // the first frame now, so width() and height() are known
        if (!load(pending_img_))
            throw IoError(s + ": no frame could be read");
        have_pending_ = true;
    }

    Next next(Frame& f, int) override {
        Image<uint8_t>& img = ring_[slot_];
        if (have_pending_) {
            std::swap(img, pending_img_);
            have_pending_ = false;
        } else {
            try {
                if (!load(img))
                    return Next::End;
            } catch (const Error& e) {
                std::fprintf(stderr, "zynqtag-track: %s\n", e.what());
                errors++;
                return Next::End;
            }
        }
        if (img.width() != width_ || img.height() != height_) {
            std::fprintf(stderr, "zynqtag-track: %s: frame %lld is %dx%d, the first was %dx%d\n",
                         cfg_.source.c_str(), static_cast<long long>(count_), img.width(),
                         img.height(), width_, height_);
            errors++;
            return Next::End;
        }
        f.gray = img.view();
        f.slot = slot_;
        f.index = count_++;
        f.capture_us = static_cast<uint64_t>(monotonic_us());
        frames_in++;
        slot_ = (slot_ + 1) % kRing;
        return Next::Frame;
    }

    bool ready() override {
        return true;
    }
    void queue_into(Accelerator& acc, const Frame& f, uint64_t cookie) override {
        acc.queue(f.gray, cookie);
    }
    void release(const Frame&) override {}
    bool live() const override {
        return false;
    }
    int width() const override {
        return width_;
    }
    int height() const override {
        return height_;
    }
    std::ptrdiff_t accel_stride() const override {
        return 0;
    }
    std::string description() const override {
        return cfg_.source;
    }

  private:
    static constexpr int kRing = 3;  // one read, one being detected, one spare

    const char* name_of(int64_t i) {
        std::snprintf(name_, sizeof name_, cfg_.source.c_str(), static_cast<int>(i));
        return name_;
    }

    bool load(Image<uint8_t>& img) {
        bool ok = false;
        if (pattern_) {
            const char* n = name_of(index_);
            if (!exists(n))
                return false;
            index_++;
            ok = read_any(n, img);
        } else if (
#ifdef ZT_TRACK_OPENCV
            !cap_ &&
#endif
            loaded_once_) {
            return false;  // a single image: one frame
        } else {
            ok = read_any(cfg_.source.c_str(), img);
        }
        if (ok && !loaded_once_) {
            width_ = img.width();
            height_ = img.height();
        }
        loaded_once_ = loaded_once_ || ok;
        return ok;
    }

    bool read_any(const char* path, Image<uint8_t>& img) {
        if (ends_with(path, ".pgm")) {
            read_pgm(path, img);
            return true;
        }
#ifdef ZT_TRACK_OPENCV
        if (cap_) {
            if (!cap_->read(mat_))
                return false;
        } else {
            mat_ = cv::imread(path, cv::IMREAD_UNCHANGED);
            if (mat_.empty())
                throw IoError(std::string(path) + ": cannot read the image");
        }
        if (mat_.channels() == 1)
            gray_ = mat_;
        else
            cv::cvtColor(mat_, gray_,
                         mat_.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
        if (gray_.depth() != CV_8U)
            throw IoError(std::string(path) + ": not an 8-bit image");
        img.resize(gray_.cols, gray_.rows);
        for (int y = 0; y < gray_.rows; ++y)
            std::memcpy(img.view().row(y), gray_.ptr(y), static_cast<std::size_t>(gray_.cols));
        return true;
#else
        throw IoError(std::string(path) + ": this build reads PGM images only (no OpenCV)");
#endif
    }

    SourceConfig cfg_;
    bool pattern_ = false;
    int64_t index_ = 0, first_ = 0, count_ = 0;
    char name_[4096];
    Image<uint8_t> ring_[kRing];
    Image<uint8_t> pending_img_;
    bool have_pending_ = false, loaded_once_ = false;
    int slot_ = 0;
    int width_ = 0, height_ = 0;
#ifdef ZT_TRACK_OPENCV
    std::unique_ptr<cv::VideoCapture> cap_;
    cv::Mat mat_, gray_;
#endif
};

}  // namespace

std::unique_ptr<Source> open_source(const SourceConfig& cfg) {
    struct stat st;
    if (cfg.source.rfind("/dev/", 0) == 0 ||
        (::stat(cfg.source.c_str(), &st) == 0 && S_ISCHR(st.st_mode)))
        return std::make_unique<CameraSource>(cfg);
    return std::make_unique<FileSource>(cfg);
}

}  // namespace zt::track
