// The C API's shared machinery (zynqtag/zynqtag.h): the per-thread last error,
// exceptions mapped to zt_status, and the struct_size rules for structs passed
// in (older, smaller structs have their missing fields defaulted; newer, larger
// ones are accepted when the unknown fields are zero) and filled in (up to the
// caller's size).
#pragma once

#include <zynqtag/zynqtag.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <exception>
#include <new>
#include <string>

#include <zynqtag/error.hpp>

namespace zt::capi {

inline thread_local std::string g_error;
inline thread_local int g_errno = 0;

inline zt_status fail(zt_status s, const char* what, int err) {
    try {
        g_error.reserve(256);  // once per thread: a usual message then allocates nothing
        g_error = what;
    } catch (...) {
    }
    g_errno = err;
    return s;
}

template <class F>
zt_status guard(F&& f) {
    try {
        f();
        g_errno = 0;
        return ZT_OK;
    } catch (const zt::Timeout& e) {
        return fail(ZT_ERR_TIMEOUT, e.what(), e.error_code());
    } catch (const zt::InvalidArgument& e) {
        return fail(ZT_ERR_INVALID, e.what(), e.error_code() ? e.error_code() : EINVAL);
    } catch (const zt::DeviceError& e) {
        return fail(ZT_ERR_DEVICE, e.what(), e.error_code());
    } catch (const zt::IoError& e) {
        return fail(ZT_ERR_IO, e.what(), e.error_code());
    } catch (const zt::Error& e) {
        return fail(ZT_ERR_DEVICE, e.what(), e.error_code());
    } catch (const std::bad_alloc&) {
        return fail(ZT_ERR_NOMEM, "out of memory", ENOMEM);
    } catch (const std::exception& e) {
        return fail(ZT_ERR_INTERNAL, e.what(), 0);
    } catch (...) {
        return fail(ZT_ERR_INTERNAL, "unknown exception", 0);
    }
}

inline zt_status null_arg(const char* fn) {
    return fail(ZT_ERR_INVALID, (std::string(fn) + ": NULL argument").c_str(), EINVAL);
}

// A struct given to the library: `full` holds this library's defaults and
// receives the caller's fields. Throws InvalidArgument (named after fn).
template <class T>
void read_struct(const T* in, T& full, const char* fn, const char* type) {
    const std::size_t n = in->struct_size;
    if (n < sizeof(std::size_t))
        throw InvalidArgument(std::string(fn) + ": " + type + ".struct_size is " +
                              std::to_string(n) + " (initialize it with " + type + "_init)");
    if (n > sizeof(T)) {
        const auto* extra = reinterpret_cast<const unsigned char*>(in) + sizeof(T);
        for (std::size_t i = 0; i < n - sizeof(T); ++i)
            if (extra[i])
                throw InvalidArgument(std::string(fn) + ": " + type + " of " + std::to_string(n) +
                                      " bytes sets fields this library (" +
                                      std::to_string(sizeof(T)) + " bytes) does not know");
    }
    std::memcpy(&full, in, std::min(n, sizeof(T)));
    full.struct_size = sizeof(T);
}

// A struct the library fills in, up to the caller's size. Throws InvalidArgument.
template <class T>
void write_struct(T* out, const T& full, const char* fn, const char* type) {
    const std::size_t n = out->struct_size;
    if (n < sizeof(std::size_t))
        throw InvalidArgument(std::string(fn) + ": " + type + ".struct_size is " +
                              std::to_string(n) + " (initialize it with " + type + "_init)");
    std::memcpy(out, &full, std::min(n, sizeof(T)));
    out->struct_size = n;
}

}  // namespace zt::capi
