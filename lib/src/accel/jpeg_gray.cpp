// zt::JpegGrayDecoder: libjpeg-turbo's decompressor, the luma only, with an
// arena for its per-image memory and a longjmp error handler.
#include <zynqtag/jpeg_gray.hpp>

#include <zynqtag/error.hpp>

#ifdef ZT_HAVE_LIBJPEG

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <vector>

// jpeglib.h needs FILE and size_t declared first.
#include <jerror.h>
#include <jpeglib.h>

namespace zt {

namespace {

constexpr std::size_t kAlign = 64;          // libjpeg-turbo's SIMD reads whole vectors
constexpr std::size_t kChunk = 256 * 1024;  // arena growth step

std::size_t round_up(std::size_t n, std::size_t a) {
    return (n + a - 1) / a * a;
}

// JPOOL_IMAGE memory: chunks kept for the decoder's life, handed out again
// from the start at every image, so a frame like the one before allocates
// nothing. libjpeg asks for the same sizes in the same order each time.
class Arena {
  public:
    ~Arena() {
        for (Chunk& c : chunks_)
            std::free(c.base);
    }
    void* get(std::size_t n) {
        n = round_up(n ? n : 1, kAlign);
        while (cur_ < chunks_.size()) {
            Chunk& c = chunks_[cur_];
            if (c.used + n <= c.size) {
                void* p = c.base + c.used;
                c.used += n;
                return p;
            }
            ++cur_;
        }
        Chunk c;
        c.size = std::max(kChunk, n);
        if (posix_memalign(reinterpret_cast<void**>(&c.base), kAlign, c.size) != 0)
            return nullptr;
        c.used = n;
        chunks_.push_back(c);
        cur_ = chunks_.size() - 1;
        return c.base;
    }
    void reset() {
        for (Chunk& c : chunks_)
            c.used = 0;
        cur_ = 0;
    }

  private:
    struct Chunk {
        unsigned char* base = nullptr;
        std::size_t size = 0, used = 0;
    };
    std::vector<Chunk> chunks_;
    std::size_t cur_ = 0;
};

}  // namespace

struct JpegGrayDecoder::Impl {
    struct Err {
        jpeg_error_mgr pub;
        std::jmp_buf jump;
    };
    jpeg_decompress_struct d{};
    Err err{};
    Arena arena;
    jpeg_memory_mgr orig{};  // libjpeg's own methods, for the permanent pool
    char reason[JMSG_LENGTH_MAX] = "";
    uint64_t decoded = 0, failed = 0;
    bool created = false;

    // the frame being decoded (decode()'s arguments, out of the setjmp frame)
    const uint8_t* in = nullptr;
    std::size_t in_size = 0;
    Plane8 out;

    static Impl& of(j_common_ptr c) { return *static_cast<Impl*>(c->client_data); }

    [[noreturn]] static void on_error(j_common_ptr c) {
        Impl& m = of(c);
        (*c->err->format_message)(c, m.reason);
        std::longjmp(m.err.jump, 1);
    }
    // Warnings (level -1) mean the pixels are not the camera's: libjpeg
    // carries on with grey or garbage, so the frame is refused. Those about
    // metadata only leave the pixels alone.
    static void on_message(j_common_ptr c, int level) {
        if (level >= 0)
            return;  // trace messages
        const int code = c->err->msg_code;
        if (code == JWRN_JFIF_MAJOR || code == JWRN_ADOBE_XFORM)
            return;
        Impl& m = of(c);
        (*c->err->format_message)(c, m.reason);
        std::longjmp(m.err.jump, 2);
    }
    static void on_output(j_common_ptr) {}

    static void* small(j_common_ptr c, int pool, std::size_t n) {
        Impl& m = of(c);
        if (pool == JPOOL_PERMANENT)
            return m.orig.alloc_small(c, pool, n);
        void* p = m.arena.get(n);
        if (!p)
            ERREXIT1(c, JERR_OUT_OF_MEMORY, 0);
        return p;
    }
    static void* large(j_common_ptr c, int pool, std::size_t n) {
        Impl& m = of(c);
        if (pool == JPOOL_PERMANENT)
            return m.orig.alloc_large(c, pool, n);
        return small(c, pool, n);
    }
    // Rows padded and aligned as libjpeg-turbo's own (its SIMD code reads
    // and writes past the last sample of a row, up to the alignment).
    static JSAMPARRAY sarray(j_common_ptr c, int pool, JDIMENSION per_row, JDIMENSION rows) {
        if (pool == JPOOL_PERMANENT)
            return of(c).orig.alloc_sarray(c, pool, per_row, rows);
        const std::size_t bytes = round_up(per_row * sizeof(JSAMPLE), 2 * kAlign);
        auto* a = static_cast<JSAMPARRAY>(small(c, pool, rows * sizeof(JSAMPROW)));
        for (JDIMENSION r = 0; r < rows; ++r)
            a[r] = static_cast<JSAMPROW>(small(c, pool, bytes));
        return a;
    }
    static JBLOCKARRAY barray(j_common_ptr c, int pool, JDIMENSION per_row, JDIMENSION rows) {
        if (pool == JPOOL_PERMANENT)
            return of(c).orig.alloc_barray(c, pool, per_row, rows);
        auto* a = static_cast<JBLOCKARRAY>(small(c, pool, rows * sizeof(JBLOCKROW)));
        for (JDIMENSION r = 0; r < rows; ++r)
            a[r] = static_cast<JBLOCKROW>(small(c, pool, per_row * sizeof(JBLOCK)));
        return a;
    }
    static void free_pool(j_common_ptr c, int pool) {
        Impl& m = of(c);
        if (pool == JPOOL_IMAGE)
            m.arena.reset();
        m.orig.free_pool(c, pool);  // what libjpeg allocated itself (virtual arrays)
    }

    // The decode, called under decode()'s setjmp.
    void run() {
        jpeg_mem_src(&d, in, static_cast<unsigned long>(in_size));
        if (jpeg_read_header(&d, TRUE) != JPEG_HEADER_OK)
            ERREXIT(&d, JERR_NO_IMAGE);
        if (d.image_width != static_cast<JDIMENSION>(out.width) ||
            d.image_height != static_cast<JDIMENSION>(out.height)) {
            std::snprintf(reason, sizeof reason, "the JPEG is %ux%u, the frame %dx%d",
                          d.image_width, d.image_height, out.width, out.height);
            std::longjmp(err.jump, 3);
        }
        d.out_color_space = JCS_GRAYSCALE;
        d.scale_num = d.scale_denom = 1;
        d.dct_method = JDCT_ISLOW;  // the exact IDCT: what other decoders give
        d.buffered_image = FALSE;
        d.quantize_colors = FALSE;
        jpeg_start_decompress(&d);
        JSAMPROW rows[16];
        while (d.output_scanline < d.output_height) {
            const JDIMENSION y0 = d.output_scanline;
            const JDIMENSION n = std::min<JDIMENSION>(16, d.output_height - y0);
            for (JDIMENSION i = 0; i < n; ++i)
                rows[i] = out.row(static_cast<int>(y0 + i));
            jpeg_read_scanlines(&d, rows, n);
        }
        jpeg_finish_decompress(&d);
    }
};

JpegGrayDecoder::JpegGrayDecoder() : impl_(std::make_unique<Impl>()) {
    Impl& m = *impl_;
    m.d.err = jpeg_std_error(&m.err.pub);
    m.err.pub.error_exit = Impl::on_error;
    m.err.pub.emit_message = Impl::on_message;
    m.err.pub.output_message = Impl::on_output;
    m.d.client_data = &m;
    if (setjmp(m.err.jump) != 0)
        throw InvalidArgument(std::string("JPEG decoder: ") + m.reason);
    jpeg_create_decompress(&m.d);
    m.created = true;
    m.orig = *m.d.mem;
    m.d.mem->alloc_small = Impl::small;
    m.d.mem->alloc_large = Impl::large;
    m.d.mem->alloc_sarray = Impl::sarray;
    m.d.mem->alloc_barray = Impl::barray;
    m.d.mem->free_pool = Impl::free_pool;
}

JpegGrayDecoder::~JpegGrayDecoder() {
    if (impl_ && impl_->created)
        jpeg_destroy_decompress(&impl_->d);
}

bool JpegGrayDecoder::available() {
    return true;
}

bool JpegGrayDecoder::decode(const uint8_t* data, std::size_t size, Plane8 out) {
    Impl* const m = impl_.get();
    m->in = data;
    m->in_size = size;
    m->out = out;
    m->reason[0] = '\0';
    if (!data || size == 0) {
        std::snprintf(m->reason, sizeof m->reason, "empty frame (0 bytes)");
        ++m->failed;
        return false;
    }
    // libjpeg's errors and warnings come back here, its state then aborted.
    if (setjmp(m->err.jump) != 0) {
        jpeg_abort_decompress(&m->d);
        ++m->failed;
        return false;
    }
    m->run();
    ++m->decoded;
    return true;
}

const char* JpegGrayDecoder::reason() const {
    return impl_->reason;
}
uint64_t JpegGrayDecoder::decoded() const {
    return impl_->decoded;
}
uint64_t JpegGrayDecoder::failed() const {
    return impl_->failed;
}

}  // namespace zt

#else  // built without libjpeg-turbo

namespace zt {

struct JpegGrayDecoder::Impl {};

JpegGrayDecoder::JpegGrayDecoder() {
    throw InvalidArgument(
        "JPEG decoder: this libzynqtag was built without libjpeg-turbo (Debian: "
        "libjpeg62-turbo-dev), so MJPEG and JPEG cameras are not supported");
}
JpegGrayDecoder::~JpegGrayDecoder() = default;
bool JpegGrayDecoder::available() {
    return false;
}
bool JpegGrayDecoder::decode(const uint8_t*, std::size_t, Plane8) {
    return false;
}
const char* JpegGrayDecoder::reason() const {
    return "built without libjpeg-turbo";
}
uint64_t JpegGrayDecoder::decoded() const {
    return 0;
}
uint64_t JpegGrayDecoder::failed() const {
    return 0;
}

}  // namespace zt

#endif
