#include "neuromod/core/strings.h"

#include <gtest/gtest.h>

namespace neuromod {
namespace {

TEST(Split, KeepsEmptyFields) {
  EXPECT_EQ(Split("a.b.c", '.'), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(Split("a..b", '.'), (std::vector<std::string>{"a", "", "b"}));
  EXPECT_EQ(Split("0,1,", ','), (std::vector<std::string>{"0", "1", ""}));
  EXPECT_EQ(Split("", ','), (std::vector<std::string>{""}));
  EXPECT_EQ(Split("solo", ','), (std::vector<std::string>{"solo"}));
}

}  // namespace
}  // namespace neuromod
