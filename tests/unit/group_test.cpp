#include "eq/group.hpp"

#include <gtest/gtest.h>

#include "eq/error.hpp"

namespace eq {
namespace {

TEST(Group, ParsesNames) {
  EXPECT_EQ(Group::parse("C4").order(), 4);
  EXPECT_EQ(Group::parse("D4").order(), 8);
  EXPECT_EQ(Group::parse("d1").order(), 2);
  EXPECT_THROW(Group::parse("C0"), UsageError);
  EXPECT_THROW(Group::parse("X4"), UsageError);
  EXPECT_THROW(Group::parse("C"), UsageError);
  EXPECT_THROW(Group::parse("C04"), UsageError);
  EXPECT_THROW(Group::parse("C361"), UsageError);
}

}  // namespace
}  // namespace eq
