#include "math/Vec3.h"

#include <gtest/gtest.h>

#include "math/Bounds3.h"

namespace vicinity {
namespace {

TEST(Vec3, ArithmeticAndProducts) {
  const Vec3d a{1, 2, 3}, b{4, 5, 6};
  EXPECT_EQ(a + b, Vec3d(5, 7, 9));
  EXPECT_EQ(b - a, Vec3d(3, 3, 3));
  EXPECT_DOUBLE_EQ(dot(a, b), 32.0);
  EXPECT_EQ(cross(Vec3d(1, 0, 0), Vec3d(0, 1, 0)), Vec3d(0, 0, 1));
  EXPECT_DOUBLE_EQ(length(Vec3d(3, 4, 12)), 13.0);
}

TEST(Bounds3, EmptyUntilExtendedThenExact) {
  Bounds3d b;
  EXPECT_TRUE(b.empty());
  b.extend(Vec3d(1, 2, 3));
  EXPECT_FALSE(b.empty());
  EXPECT_EQ(b.lo, Vec3d(1, 2, 3));
  EXPECT_EQ(b.hi, Vec3d(1, 2, 3));
  b.extend(Vec3d(-1, 4, 3));
  EXPECT_EQ(b.centre(), Vec3d(0, 3, 3));
  EXPECT_TRUE(b.contains(Vec3d(0, 2.5, 3)));
  EXPECT_FALSE(b.contains(Vec3d(0, 2.5, 3.1)));
}

}  // namespace
}  // namespace vicinity
