#include <gtest/gtest.h>
TEST(DetectAlloc, Placeholder) { GTEST_SKIP(); }
