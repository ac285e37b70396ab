#include "neuromod/core/strings.h"

#include <gtest/gtest.h>

namespace neuromod {
namespace {
namespace strings_test {

TEST(Split, KeepsEmptyFields) {
  EXPECT_EQ(Split("a.b.c", '.'), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(Split("a..b", '.'), (std::vector<std::string>{"a", "", "b"}));
  EXPECT_EQ(Split("0,1,", ','), (std::vector<std::string>{"0", "1", ""}));
  EXPECT_EQ(Split("", ','), (std::vector<std::string>{""}));
  EXPECT_EQ(Split("solo", ','), (std::vector<std::string>{"solo"}));
}

TEST(Join, PutsTheSeparatorBetweenItemsOnly) {
  EXPECT_EQ(Join({"a", "b", "c"}, ", "), "a, b, c");
  EXPECT_EQ(Join({"solo"}, ", "), "solo");
  EXPECT_EQ(Join({}, ", "), "");
  EXPECT_EQ(Join({"", ""}, "."), ".");
  EXPECT_EQ(Join(Split("x.y..z", '.'), "."), "x.y..z");
}

}  // namespace strings_test
}  // namespace
}  // namespace neuromod
