// Project-written stand-in for Xilinx's ap_uint<W> (ap_int.h), used only when the
// Xilinx headers are absent, so the core's C simulation builds with plain g++.
//
// It declares a subset of the members of Xilinx's C simulation model (include/
// ap_int.h and ap_int_base.h of Xilinx/HLS_arbitrary_Precision_Types,
// Apache-2.0), each with Xilinx's signature and constness:
//  - ap_uint(); template <int W2> ap_uint(const ap_uint<W2>&); one implicit
//    constructor per C integer type (bool, char, signed char, unsigned char,
//    short, unsigned short, int, unsigned int, long, unsigned long, ap_slong,
//    ap_ulong), each keeping the low W bits;
//  - operator RetType() const, RetType being ap_ulong at every width (Xilinx's
//    retval<AP_MAX((W + 7) / 8, 8), false>::Type: the narrower retval
//    specialisations exist in ap_int_base.h but AP_MAX never selects them);
//  - unsigned to_uint() const and ap_ulong to_uint64() const.
// Code that needs more does not compile here. Arithmetic, logic, shift and
// comparison operators are deleted: Xilinx's ap_uint defines its own, with
// widened results, which the conversion to RetType would otherwise silently
// replace by C's arithmetic. Storage is one native unsigned integer, so
// sizeof(ap_uint<64>) is 8 (as with Xilinx's model) and a vector of 64-bit beats
// is a plain array. tests/hls/hls_decls_probe.cpp records and compares the
// declarations.
#pragma once

#include <cstdint>
#include <type_traits>

typedef signed long long ap_slong;
typedef unsigned long long ap_ulong;

template <int W>
struct ap_uint {
    static_assert(W >= 1 && W <= 64, "the stand-in covers 1..64 bits");
    // Xilinx's retval<AP_MAX((W + 7) / 8, 8), false>::Type, i.e. ap_ulong.
    typedef ap_ulong RetType;

    ap_uint() : v_(0) {}
    template <int W2>
    ap_uint(const ap_uint<W2>& op)  // NOLINT(google-explicit-constructor): as Xilinx's
        : v_(keep(op.to_uint64())) {}

#define ZT_AP_UINT_CTOR(TYPE) \
    ap_uint(TYPE val) : v_(keep(static_cast<ap_ulong>(val))) {}  // NOLINT: as Xilinx's
    ZT_AP_UINT_CTOR(bool)
    ZT_AP_UINT_CTOR(char)
    ZT_AP_UINT_CTOR(signed char)
    ZT_AP_UINT_CTOR(unsigned char)
    ZT_AP_UINT_CTOR(short)
    ZT_AP_UINT_CTOR(unsigned short)
    ZT_AP_UINT_CTOR(int)
    ZT_AP_UINT_CTOR(unsigned int)
    ZT_AP_UINT_CTOR(long)
    ZT_AP_UINT_CTOR(unsigned long)
    ZT_AP_UINT_CTOR(ap_slong)
    ZT_AP_UINT_CTOR(ap_ulong)
#undef ZT_AP_UINT_CTOR

    operator RetType() const {
        return static_cast<RetType>(v_);
    }  // NOLINT: as Xilinx's
    unsigned to_uint() const {
        return static_cast<unsigned>(v_);
    }
    ap_ulong to_uint64() const {
        return v_;
    }

  private:
    static ap_ulong keep(ap_ulong v) {
        return W == 64 ? v : v & ((ap_ulong{1} << (W % 64)) - 1);
    }
    typedef typename std::conditional<
        (W <= 8), uint8_t,
        typename std::conditional<
            (W <= 16), uint16_t,
            typename std::conditional<(W <= 32), uint32_t, uint64_t>::type>::type>::type Storage;
    Storage v_;
};

// No operators: see the top of this file.
#define ZT_AP_UINT_NO_OPERATOR(OP)                          \
    template <int W, class T>                               \
    void operator OP(const ap_uint<W>&, const T&) = delete; \
    template <int W, class T>                               \
    void operator OP(const T&, const ap_uint<W>&) = delete; \
    template <int W, int W2>                                \
    void operator OP(const ap_uint<W>&, const ap_uint<W2>&) = delete;
ZT_AP_UINT_NO_OPERATOR(+)
ZT_AP_UINT_NO_OPERATOR(-)
ZT_AP_UINT_NO_OPERATOR(*)
ZT_AP_UINT_NO_OPERATOR(/)
ZT_AP_UINT_NO_OPERATOR(%)
ZT_AP_UINT_NO_OPERATOR(&)
ZT_AP_UINT_NO_OPERATOR(|)
ZT_AP_UINT_NO_OPERATOR(^)
ZT_AP_UINT_NO_OPERATOR(<<)
ZT_AP_UINT_NO_OPERATOR(>>)
ZT_AP_UINT_NO_OPERATOR(<)
ZT_AP_UINT_NO_OPERATOR(>)
ZT_AP_UINT_NO_OPERATOR(<=)
ZT_AP_UINT_NO_OPERATOR(>=)
ZT_AP_UINT_NO_OPERATOR(==)
ZT_AP_UINT_NO_OPERATOR(!=)
#undef ZT_AP_UINT_NO_OPERATOR
