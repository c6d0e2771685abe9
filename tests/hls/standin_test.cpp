// The project's stand-ins for hls::stream and ap_uint (hls/sim/) behave as the
// Xilinx types do in the ways hls/zt_core.cpp relies on, so the C simulation
// proves the real core's behaviour and not an artefact of the stand-ins.
#include <gtest/gtest.h>

#include <cstdint>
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

TEST(ApUint, ConvertsToTheSmallestNativeType) {
    static_assert(std::is_same_v<ap_uint<8>::native_type, uint8_t>);
    static_assert(std::is_same_v<ap_uint<12>::native_type, uint16_t>);
    static_assert(std::is_same_v<ap_uint<18>::native_type, uint32_t>);
    static_assert(std::is_same_v<ap_uint<64>::native_type, uint64_t>);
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

TEST(Stream, ReadingEmptyThrowsAndNamesTheStream) {
    hls::stream<uint8_t> s("gray");
    try {
        s.read();
        FAIL() << "read of an empty stream returned";
    } catch (const std::logic_error& e) {
        EXPECT_NE(std::string(e.what()).find("'gray'"), std::string::npos) << e.what();
    }
}

// Linked against the stand-ins, the core runs: a refused frame (width 8 < 16)
// touches no memory (hls.csim covers every other behaviour).
TEST(Core, RefusedFrameTouchesNothing) {
    zt_beat_t src[4] = {}, out[4];
    for (auto& b : out)
        b = zt_beat_t(uint64_t{0xa5a5a5a5a5a5a5a5});
    zt_core(8, 8, 8, 8, 16, 16, 1024, 0, ZT_REG_PLANES_ALL, src, out, out, out);  // width 8
    for (const auto& b : out)
        EXPECT_EQ(b.to_uint64(), uint64_t{0xa5a5a5a5a5a5a5a5});
}
