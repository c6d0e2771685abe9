// Counts every malloc-family call of the process while g_counting is set:
// glibc's allocator entry points are interposed here and forwarded to
// __libc_*, so operator new, std::vector, std::string, exceptions and anything
// the library calls in C are all seen. For tests that prove steady-state
// frames allocate nothing. Include it in exactly one source file of a test
// program (it defines the interposed functions).
#pragma once

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);
}

inline std::atomic<long> g_allocs{0};
inline std::atomic<bool> g_counting{false};

namespace zt_test_alloc {
inline void count() {
    if (g_counting.load(std::memory_order_relaxed))
        g_allocs.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace zt_test_alloc

extern "C" {
void* malloc(size_t n) {
    zt_test_alloc::count();
    return __libc_malloc(n);
}
void* calloc(size_t a, size_t b) {
    zt_test_alloc::count();
    return __libc_calloc(a, b);
}
void* realloc(void* p, size_t n) {
    zt_test_alloc::count();
    return __libc_realloc(p, n);
}
void free(void* p) {
    __libc_free(p);
}
void* memalign(size_t a, size_t n) {
    zt_test_alloc::count();
    return __libc_memalign(a, n);
}
void* aligned_alloc(size_t a, size_t n) {
    zt_test_alloc::count();
    return __libc_memalign(a, n);
}
int posix_memalign(void** out, size_t a, size_t n) {
    zt_test_alloc::count();
    void* p = __libc_memalign(a, n);
    if (!p)
        return ENOMEM;
    *out = p;
    return 0;
}
}

// Heap allocations made while f() runs.
template <class F>
long allocations_during(F&& f) {
    g_allocs = 0;
    g_counting = true;
    f();
    g_counting = false;
    return g_allocs.load();
}
