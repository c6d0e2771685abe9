/*
 * What libzynqtag.so exports. The library is built with -fvisibility=hidden
 * and -fvisibility-inlines-hidden, so a symbol is part of its ABI only when a
 * public header marks it ZT_EXPORT: every class and function of
 * lib/include/zynqtag/, the C API of zynqtag.h included. Everything else
 * (namespace zt::detail, the stages of the detector, the backends) stays
 * inside the library and may change without a new SONAME (docs/packages.md).
 *
 * ZT_LOCAL hides a private member of an exported class whose signature names
 * a library internal: nothing outside the library can call it.
 *
 * C and C++ (zynqtag.h includes it). The same attribute serves the build of
 * the library and its users: on ELF, default visibility both defines and
 * imports.
 */
#ifndef ZYNQTAG_EXPORT_H
#define ZYNQTAG_EXPORT_H

#if defined(__GNUC__) || defined(__clang__)
#define ZT_EXPORT __attribute__((visibility("default")))
#define ZT_LOCAL __attribute__((visibility("hidden")))
#else
#define ZT_EXPORT
#define ZT_LOCAL
#endif

#endif /* ZYNQTAG_EXPORT_H */
