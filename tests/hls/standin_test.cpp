// The project's stand-ins for hls::stream and ap_uint (hls/sim/) behave as the
// Xilinx types do in the ways hls/zt_core.cpp relies on, so the C simulation
// proves the real core's behaviour and not an artefact of the stand-ins.
#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "zt_core.hpp"

#if __has_include(<hls_stream.h>)
#error "the Xilinx headers are on the include path: this test is for the stand-ins"
#endif

TEST(ApUint, TruncatesToWidthOnConstruction) {
    EXPECT_EQ(ap_uint<12>(4097).to_uint(), 1u);
    EXPECT_EQ(ap_uint<12>(4095).to_uint(), 4095u);
    EXPECT_EQ(ap_uint<18>(1u << 18).to_uint(), 0u);
    EXPECT_EQ(ap_uint<18>((1u << 18) - 1).to_uint(), (1u << 18) - 1);
    EXPECT_EQ(ap_uint<8>(-1).to_uint(), 255u);  // two's complement, as ap_uint
    EXPECT_EQ(ap_uint<64>(~uint64_t{0}).to_uint64(), ~uint64_t{0});
    EXPECT_EQ(ap_uint<12>(ap_uint<18>(0x12345)).to_uint(), 0x345u);
}

TEST(ApUint, ConvertsToXilinxsRetType) {
    // ap_int_base's RetType: retval<AP_MAX((W + 7) / 8, 8), false>::Type, which is
    // ap_ulong at every width (ap_int_base.h also has narrower retval
    // specialisations for 1..4 bytes, but AP_MAX never selects them).
    static_assert(std::is_same_v<ap_uint<1>::RetType, unsigned long long>);
    static_assert(std::is_same_v<ap_uint<8>::RetType, unsigned long long>);
    static_assert(std::is_same_v<ap_uint<12>::RetType, unsigned long long>);
    static_assert(std::is_same_v<ap_uint<18>::RetType, unsigned long long>);
    static_assert(std::is_same_v<ap_uint<32>::RetType, unsigned long long>);
    static_assert(std::is_same_v<ap_uint<33>::RetType, unsigned long long>);
    static_assert(std::is_same_v<ap_uint<64>::RetType, unsigned long long>);
    const ap_uint<18> v(200000);
    const uint32_t n = v;  // implicit, as ap_uint's conversion operator
    EXPECT_EQ(n, 200000u);
}

TEST(ApUint, BeatIsEightBytesLittleEndian) {
    static_assert(sizeof(zt_beat_t) == 8);
    const zt_beat_t beat(uint64_t{0x0807060504030201});
    const unsigned char* b = reinterpret_cast<const unsigned char*>(&beat);
    for (int i = 0; i < 8; ++i)
        EXPECT_EQ(b[i], i + 1) << "pixel " << i << " of a beat must sit at byte " << i;
}

TEST(Stream, IsFirstInFirstOut) {
    hls::stream<ap_uint<12>> s("s");
    for (unsigned i = 0; i < 1000; ++i)
        s.write(ap_uint<12>(i));
    EXPECT_EQ(s.size(), 1000u);
    for (unsigned i = 0; i < 1000; ++i)
        ASSERT_EQ(s.read().to_uint(), i);
    EXPECT_TRUE(s.empty());
}

// As Xilinx's model: a warning on std::cout and T(); the stand-in counts it too.
TEST(Stream, ReadingEmptyWarnsReturnsDefaultAndIsCounted) {
    zt_sim::reset_empty_reads();
    hls::stream<uint8_t> s("gray");
    s.write(7);
    EXPECT_EQ(s.read(), 7);
    testing::internal::CaptureStdout();
    const uint8_t v = s.read();
    const std::string said = testing::internal::GetCapturedStdout();
    EXPECT_EQ(v, 0);
    EXPECT_NE(said.find("WARNING"), std::string::npos) << said;
    EXPECT_NE(said.find("'gray'"), std::string::npos) << said;
    EXPECT_EQ(zt_sim::empty_reads(), 1u);
    uint8_t w = 9;
    EXPECT_FALSE(s.read_nb(w));
    EXPECT_EQ(w, 0);
    EXPECT_EQ(zt_sim::empty_reads(), 1u);  // read_nb is not a blocking read
    zt_sim::reset_empty_reads();
}

// Arithmetic on a stand-in ap_uint does not compile (Xilinx's widens results).
template <class A, class B, class = void>
struct can_add : std::false_type {};
template <class A, class B>
struct can_add<A, B, decltype(void(std::declval<A>() + std::declval<B>()))> : std::true_type {};
static_assert(!can_add<ap_uint<12>, int>::value, "ap_uint + int must not compile");
static_assert(!can_add<int, ap_uint<12>>::value, "int + ap_uint must not compile");
static_assert(!can_add<ap_uint<12>, ap_uint<14>>::value, "ap_uint + ap_uint must not compile");
static_assert(can_add<unsigned, int>::value, "the trait itself works");

// Linked against the stand-ins, the core runs: a refused frame (width 8 < 16)
// touches no memory (hls.csim covers every other behaviour).
TEST(Core, RefusedFrameTouchesNothing) {
    zt_beat_t src[4] = {}, out[4];
    for (auto& b : out)
        b = zt_beat_t(uint64_t{0xa5a5a5a5a5a5a5a5});
    uint32_t ident = 0, version = 0;
    zt_core(8, 8, 8, 8, 16, 16, 1024, 0, ZT_REG_PLANES_ALL, 0, 0, 0, 0, src, out, out, out, &ident,
            &version);  // width 8
    for (const auto& b : out)
        EXPECT_EQ(b.to_uint64(), uint64_t{0xa5a5a5a5a5a5a5a5});
    EXPECT_EQ(ident, ZT_IDENT_VALUE);
    EXPECT_EQ(version, ZT_VERSION_VALUE);
}

// The threaded DATAFLOW mode: bounded FIFOs, and a deadlock detector that
// must fire on a region that needs more depth than it has, and stay quiet on
// one that has enough.
namespace {

struct ThreadedMode {
    explicit ThreadedMode(std::map<std::string, std::size_t> depths) {
        zt_sim::config().threaded = true;
        zt_sim::config().depths = std::move(depths);
    }
    ~ThreadedMode() { zt_sim::config() = zt_sim::Config(); }
};

// A reconvergent pair: the producer writes 8 to `a`, then 8 to `b`; the
// consumer alternates b, a. It needs `a` 8 deep.
void reconvergent_region() {
    hls::stream<int> a("a"), b("b");
    int sum = 0;
    zt_sim::process([&] {
        for (int i = 0; i < 8; ++i)
            a.write(i);
        for (int i = 0; i < 8; ++i)
            b.write(i);
    });
    zt_sim::process([&] {
        for (int i = 0; i < 8; ++i)
            sum += b.read() + a.read();
    });
    zt_sim::join();
    EXPECT_EQ(sum, 56);
}

}  // namespace

TEST(ThreadedDataflow, EnoughDepthCompletes) {
    ThreadedMode mode({{"a", 8}, {"b", 2}});
    EXPECT_NO_THROW(reconvergent_region());
}

TEST(ThreadedDataflow, TooLittleDepthIsReportedAsDeadlock) {
    ThreadedMode mode({{"a", 2}, {"b", 2}});
    try {
        reconvergent_region();
        FAIL() << "a region that needs `a` 8 deep completed with depth 2";
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("DATAFLOW deadlock"), std::string::npos) << what;
        EXPECT_NE(what.find("a=2/2"), std::string::npos) << what;
        EXPECT_NE(what.find("b=0/2"), std::string::npos) << what;
    }
}

TEST(ThreadedDataflow, ConsumerReadingMoreThanProducedIsReported) {
    ThreadedMode mode({{"s", 4}});
    hls::stream<int> s("s");
    zt_sim::process([&] {
        for (int i = 0; i < 5; ++i)
            s.write(i);
    });
    zt_sim::process([&] {
        for (int i = 0; i < 6; ++i)
            s.read();
    });
    EXPECT_THROW(zt_sim::join(), std::runtime_error);
}

TEST(ThreadedDataflow, StreamWithoutDepthPragmaIsRefused) {
    ThreadedMode mode({{"known", 2}});
    EXPECT_THROW(hls::stream<int>("unknown"), std::logic_error);
}
