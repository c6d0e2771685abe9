// Declaration probe of hls::stream<T> and ap_uint<W>: prints, one line each, the
// facts about the two types that code can observe at compile time (which
// member calls compile on a const and on a non-const object and what they
// return, which constructions and conversions compile, which conversion
// operator exists) and a few run-time behaviours (what a read of an empty
// stream does, truncation on construction).
//
// Built twice: against the project's stand-ins (hls/sim/) and, where they are
// installed, against Xilinx's own headers ($XILINX_HLS/include, or a checkout
// of Xilinx/HLS_arbitrary_Precision_Types/include). ctest compares each output
// with tests/hls/hls_decls.expected, the same facts written down from Xilinx's
// open-source C simulation headers (include/hls_stream.h, ap_int.h,
// ap_int_base.h of Xilinx/HLS_arbitrary_Precision_Types, Apache-2.0). So the
// stand-ins declare what Xilinx declares, and that record is itself checked
// against the real headers wherever they are present.
//
// C++14, as Vitis HLS compiles C simulation code.
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <type_traits>
#include <typeinfo>
#include <utility>
#include <vector>

#include <cxxabi.h>

#if ZT_PROBE_STANDINS
#include "sim/zt_ap_uint.hpp"
#include "sim/zt_hls_stream.hpp"
#else
#include <ap_int.h>
#include <hls_stream.h>
#endif

namespace {

template <class...>
struct make_void {
    typedef void type;
};
template <class... T>
using void_t = typename make_void<T...>::type;

template <class T>
std::string type_name() {
    int status = 0;
    char* d = abi::__cxa_demangle(typeid(T).name(), nullptr, nullptr, &status);
    std::string s = status == 0 && d ? d : typeid(T).name();
    std::free(d);
    if (std::is_const<typename std::remove_reference<T>::type>::value)
        s = "const " + s;
    if (std::is_lvalue_reference<T>::value)
        s += "&";
    return s;
}

std::vector<std::string>& lines() {
    static std::vector<std::string> l;
    return l;
}
void line(const std::string& s) {
    lines().push_back(s);
}
const char* yes(bool b) {
    return b ? "yes" : "no";
}

// PROBE(label, Class, call): the type of std::declval<X&>().call with X the
// class and the const class, or "-" where that does not compile.
#define ZT_CAT2(a, b) a##b
#define ZT_CAT(a, b) ZT_CAT2(a, b)
#define PROBE(label, Class, call)                                                            \
    template <class X, class = void>                                                         \
    struct ZT_CAT(probe_, __LINE__) {                                                        \
        static std::string type() { return "-"; }                                            \
    };                                                                                       \
    template <class X>                                                                       \
    struct ZT_CAT(probe_, __LINE__)<X, void_t<decltype(std::declval<X&>().call)>> {          \
        static std::string type() { return type_name<decltype(std::declval<X&>().call)>(); } \
    };                                                                                       \
    struct ZT_CAT(reg_, __LINE__) {                                                          \
        ZT_CAT(reg_, __LINE__)() {                                                           \
            line(std::string(label) + ": non-const " + ZT_CAT(probe_, __LINE__) < Class >    \
                 ::type() + ", const " + ZT_CAT(probe_, __LINE__) < const Class > ::type()); \
        }                                                                                    \
    } ZT_CAT(reg_instance_, __LINE__);

// has_conversion<X, T>: X has a conversion function to exactly T.
template <class X, class T, class = void>
struct has_conversion : std::false_type {};
template <class X, class T>
struct has_conversion<X, T, void_t<decltype(&X::operator T)>> : std::true_type {};

template <class X, class T>
void conversion(std::string* out) {
    if (has_conversion<X, T>::value)
        *out += " operator " + type_name<T>() + "()";
}
template <class X>
void conversions(const char* cls) {
    std::string found;
    conversion<X, bool>(&found);
    conversion<X, unsigned char>(&found);
    conversion<X, unsigned short>(&found);
    conversion<X, unsigned int>(&found);
    conversion<X, unsigned long>(&found);
    conversion<X, unsigned long long>(&found);
    conversion<X, int>(&found);
    conversion<X, long>(&found);
    conversion<X, long long>(&found);
    line(std::string(cls) + " converts by:" + (found.empty() ? " none" : found));
}

typedef hls::stream<int> S;

// Copy-list-initialization from a std::string: compiles only through a
// non-explicit constructor (and needs no copy constructor).
void take_stream(S&&) {}
template <class = void, class = void>
struct list_init_from_string : std::false_type {};
template <class D>
struct list_init_from_string<D, void_t<decltype(take_stream({std::declval<std::string>()}))>>
    : std::true_type {};

PROBE("stream.empty()", S, empty())
PROBE("stream.full()", S, full())
PROBE("stream.size()", S, size())
PROBE("stream.read()", S, read())
PROBE("stream.read(T&)", S, read(std::declval<int&>()))
PROBE("stream.write(const T&)", S, write(std::declval<const int&>()))
PROBE("stream.read_nb(T&)", S, read_nb(std::declval<int&>()))
PROBE("stream.write_nb(const T&)", S, write_nb(std::declval<const int&>()))
PROBE("stream.operator>>(T&)", S, operator>>(std::declval<int&>()))
PROBE("stream.operator<<(const T&)", S, operator<<(std::declval<const int&>()))

typedef ap_uint<8> U8;
typedef ap_uint<12> U12;
typedef ap_uint<16> U16;
typedef ap_uint<24> U24;
typedef ap_uint<32> U32;
typedef ap_uint<40> U40;
typedef ap_uint<64> U64;

PROBE("ap_uint<12>.to_uint()", U12, to_uint())
PROBE("ap_uint<12>.to_uint64()", U12, to_uint64())
PROBE("ap_uint<64>.to_uint()", U64, to_uint())
PROBE("ap_uint<64>.to_uint64()", U64, to_uint64())

template <class T>
void implicit_from(const char* name) {
    line(std::string("ap_uint<12> implicitly from ") + name + ": " +
         yes(std::is_convertible<T, U12>::value));
}

// Reads of an empty stream: the value, and whether std::cout was told.
void empty_read_behaviour() {
    std::ostringstream said;
    std::streambuf* old = std::cout.rdbuf(said.rdbuf());
    int v = -1, w = -1;
    bool nb = true;
    {
        S s("probe");
        v = s.read();
        nb = s.read_nb(w);
        s.write(5);
        s.write(6);
        line(std::string("stream: size() after 2 writes: ") + std::to_string(s.size()) +
             ", full(): " + yes(s.full()) + ", empty(): " + yes(s.empty()));
        s.read();
        s.read();
    }
    std::cout.rdbuf(old);
    line("stream: read() of an empty stream returns " + std::to_string(v) +
         " (T()), warns on std::cout naming the stream: " +
         yes(said.str().find("WARNING") != std::string::npos &&
             said.str().find("'probe'") != std::string::npos));
    line(std::string("stream: read_nb() of an empty stream returns ") + yes(nb) + ", sets " +
         std::to_string(w));
}

}  // namespace

int main() {
    line(std::string("stream: default constructible: ") +
         yes(std::is_default_constructible<S>::value));
    line(std::string("stream: constructible from const char*: ") +
         yes(std::is_constructible<S, const char*>::value));
    line(std::string("stream: constructible from std::string: ") +
         yes(std::is_constructible<S, std::string>::value));
    line(std::string(
             "stream: copy-list-initializable from std::string (constructor not explicit): ") +
         yes(list_init_from_string<>::value));
    line(std::string("stream: copy constructible: ") + yes(std::is_copy_constructible<S>::value) +
         ", copy assignable: " + yes(std::is_copy_assignable<S>::value) +
         ", move constructible: " + yes(std::is_move_constructible<S>::value));
    line(std::string("stream: virtual destructor: ") + yes(std::has_virtual_destructor<S>::value));
    conversions<U8>("ap_uint<8>");
    conversions<U12>("ap_uint<12>");
    conversions<U16>("ap_uint<16>");
    conversions<U24>("ap_uint<24>");
    conversions<U32>("ap_uint<32>");
    conversions<U40>("ap_uint<40>");
    conversions<U64>("ap_uint<64>");
    implicit_from<bool>("bool");
    implicit_from<char>("char");
    implicit_from<signed char>("signed char");
    implicit_from<unsigned char>("unsigned char");
    implicit_from<short>("short");
    implicit_from<unsigned short>("unsigned short");
    implicit_from<int>("int");
    implicit_from<unsigned>("unsigned int");
    implicit_from<long>("long");
    implicit_from<unsigned long>("unsigned long");
    implicit_from<long long>("long long");
    implicit_from<unsigned long long>("unsigned long long");
    line(std::string("ap_uint<64> from ap_uint<12>: ") + yes(std::is_convertible<U12, U64>::value));
    line("sizeof(ap_uint<64>): " + std::to_string(sizeof(U64)));
    line("ap_uint<12>(0x1234).to_uint(): " + std::to_string(U12(0x1234).to_uint()));
    line("ap_uint<12>(-1).to_uint(): " + std::to_string(U12(-1).to_uint()));
    line("ap_uint<12>(ap_uint<40>(0x12345)).to_uint(): " +
         std::to_string(U12(U40(0x12345ull)).to_uint()));
    line("ap_uint<64>(0x123456789abcdef0).to_uint(): " +
         std::to_string(U64(0x123456789abcdef0ull).to_uint()));
    line("unsigned short(ap_uint<14>(16320)): " +
         std::to_string(static_cast<unsigned short>(ap_uint<14>(16320))));
    empty_read_behaviour();
    for (const auto& l : lines())
        std::printf("%s\n", l.c_str());
    return 0;
}
