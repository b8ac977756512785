#include "net/TokenCheck.h"

#include <gtest/gtest.h>

namespace vicinity::net {
namespace {

TEST(TokenCheck, NoTokenConfiguredAllowsAll) { EXPECT_TRUE(token_ok("", "", std::nullopt)); }

TEST(TokenCheck, BearerHeaderOrQuery) {
  EXPECT_TRUE(token_ok("s3cret", "Bearer s3cret", std::nullopt));
  EXPECT_TRUE(token_ok("s3cret", "", std::string_view("s3cret")));
  EXPECT_FALSE(token_ok("s3cret", "", std::nullopt));
  EXPECT_FALSE(token_ok("s3cret", "Bearer s3cre", std::nullopt));
  EXPECT_FALSE(token_ok("s3cret", "Bearer s3cretX", std::nullopt));
  EXPECT_FALSE(token_ok("s3cret", "Basic s3cret", std::nullopt));
  EXPECT_FALSE(token_ok("s3cret", "s3cret", std::nullopt));
  EXPECT_FALSE(token_ok("s3cret", "", std::string_view("")));
  EXPECT_FALSE(token_ok("s3cret", "Bearer ", std::string_view("nope")));
}

TEST(TokenCheck, ConstantTimeEqual) {
  EXPECT_TRUE(constant_time_equal("abc", "abc"));
  EXPECT_FALSE(constant_time_equal("abc", "abd"));
  EXPECT_FALSE(constant_time_equal("abc", "ab"));
  EXPECT_FALSE(constant_time_equal("", "a"));
  EXPECT_TRUE(constant_time_equal("", ""));
}

}  // namespace
}  // namespace vicinity::net
