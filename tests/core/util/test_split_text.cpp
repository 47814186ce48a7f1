// splitText keeps every part, empty ones too, so that the parsers that use
// it can name an empty item ("1,,2") instead of reading past it.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/util/split_text.h"

namespace mcvr {
namespace {

using Parts = std::vector<std::string>;

TEST(SplitText, EveryPartBetweenAnyOfTheSeparators) {
    EXPECT_EQ(splitText("1,2,3", ","), (Parts{"1", "2", "3"}));
    EXPECT_EQ(splitText("4x5,6", "x,"), (Parts{"4", "5", "6"}));
    EXPECT_EQ(splitText("a,,b,", ","), (Parts{"a", "", "b", ""}));
    EXPECT_EQ(splitText("", ","), (Parts{""}));
    EXPECT_EQ(splitText("no separator", ","), (Parts{"no separator"}));
}

}  // namespace
}  // namespace mcvr
