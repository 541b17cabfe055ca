// placeholder
#include <gtest/gtest.h>
TEST(OBufferFiles, Placeholder) { EXPECT_TRUE(true); }
