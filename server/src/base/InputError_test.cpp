#include "base/InputError.h"

#include <gtest/gtest.h>

namespace vicinity {
namespace {

TEST(InputError, FormatsLineAndField) {
  InputError e(InputLocation::at_line("a.csv", 12, "x"), "not a number: 'abc'");
  EXPECT_STREQ(e.what(), "a.csv:12: field 'x': not a number: 'abc'");
  ASSERT_TRUE(e.where().has_value());
  EXPECT_EQ(*e.where()->line, 12u);
}

TEST(InputError, FormatsByteOffsetWithoutField) {
  InputError e(InputLocation::at_byte("a.ply", 4096), "truncated");
  EXPECT_STREQ(e.what(), "a.ply: byte 4096: truncated");
}

}  // namespace
}  // namespace vicinity
