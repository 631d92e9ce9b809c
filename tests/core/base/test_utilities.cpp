// The shared helpers: lists in messages and options (Join, Trim, SplitList) and the median.

#include <gtest/gtest.h>

#include <limits>

#include "frustum3d/core/base/median.hpp"
#include "frustum3d/core/base/text.hpp"

namespace frustum3d {
namespace {

TEST(Text, JoinTrimAndSplit) {
    EXPECT_EQ(Join({}), "");
    EXPECT_EQ(Join({"a", "b", "c"}), "a, b, c");
    EXPECT_EQ(Join({"a", "b", "c"}, ","), "a,b,c");
    EXPECT_EQ(Join({"a", "b", "c", "d"}, ", ", 2), "a, b, ... (4 in all)");
    EXPECT_EQ(Trim("  car\t\r\n"), "car");
    EXPECT_EQ(Trim(" \t "), "");
    EXPECT_EQ(SplitList("car, truck,,bus ,"), (std::vector<std::string>{"car", "truck", "bus"}));
    EXPECT_TRUE(SplitList("").empty());
    EXPECT_EQ(SplitList("a=b;c", ';'), (std::vector<std::string>{"a=b", "c"}));
}

TEST(Median, AsNumpyComputesIt) {
    std::vector<double> odd = {5, 1, 3};
    EXPECT_EQ(MedianInPlace(odd), 3.0);
    std::vector<float> even = {4, 1, 3, 2};
    EXPECT_EQ(MedianInPlace(even), 2.5);
    std::vector<int> one = {7};
    EXPECT_EQ(MedianInPlace(one), 7.0);
    std::vector<double> none;
    EXPECT_EQ(MedianInPlace(none, -1.0), -1.0);
    std::vector<double> ties = {2, 2, 2, 9};
    EXPECT_EQ(MedianInPlace(ties), 2.0);
}

}  // namespace
}  // namespace frustum3d
