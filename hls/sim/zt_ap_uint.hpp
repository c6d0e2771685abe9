// Project-written stand-in for Xilinx's ap_uint<W> (ap_int.h), used only when the
// Xilinx headers are absent, so the core's C simulation builds with plain g++.
//
// It covers exactly what hls/zt_core.cpp uses: construction from any integer
// (truncated to W bits, as ap_uint does), implicit conversion to the smallest
// native unsigned type that holds W bits (as ap_uint's conversion operator does),
// to_uint() and to_uint64(). Storage is that native type, so sizeof(ap_uint<64>)
// is 8 and a std::vector<ap_uint<64>> is a plain array of 64-bit beats.
#pragma once

#include <cstdint>
#include <type_traits>

template <int W>
class ap_uint {
    static_assert(W >= 1 && W <= 64, "the stand-in covers 1..64 bits");

  public:
    using native_type = std::conditional_t<
        (W <= 8), uint8_t,
        std::conditional_t<(W <= 16), uint16_t, std::conditional_t<(W <= 32), uint32_t, uint64_t>>>;
    static constexpr uint64_t kMask = W == 64 ? ~uint64_t{0} : (uint64_t{1} << W) - 1;

    constexpr ap_uint() : v_(0) {}
    template <class T, std::enable_if_t<std::is_integral<T>::value, int> = 0>
    constexpr ap_uint(T v)  // NOLINT(google-explicit-constructor): as ap_uint
        : v_(static_cast<native_type>(static_cast<uint64_t>(v) & kMask)) {}
    template <int W2>
    constexpr ap_uint(const ap_uint<W2>& o)  // NOLINT(google-explicit-constructor)
        : ap_uint(o.to_uint64()) {}

    constexpr operator native_type() const { return v_; }  // NOLINT: as ap_uint
    constexpr uint32_t to_uint() const { return static_cast<uint32_t>(v_); }
    constexpr uint64_t to_uint64() const { return v_; }

  private:
    native_type v_;
};
