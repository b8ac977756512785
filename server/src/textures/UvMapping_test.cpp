#include "textures/UvMapping.h"

#include <gtest/gtest.h>

#include "math/Rng.h"

namespace vicinity {
namespace {

TEST(UvMapping, TheConventionAtKnownDirections) {
  const auto pz = uv_of_direction(Vec3d(0, 0, 1)), mz = uv_of_direction(Vec3d(0, 0, -1));
  EXPECT_DOUBLE_EQ(pz.v, 0.0);
  EXPECT_DOUBLE_EQ(mz.v, 1.0);
  const auto px = uv_of_direction(Vec3d(1, 0, 0)), py = uv_of_direction(Vec3d(0, 1, 0));
  const auto mx = uv_of_direction(Vec3d(-1, 0, 0)), my = uv_of_direction(Vec3d(0, -1, 0));
  EXPECT_DOUBLE_EQ(px.u, 0.0);
  EXPECT_DOUBLE_EQ(py.u, 0.25);
  EXPECT_DOUBLE_EQ(mx.u, 0.5);
  EXPECT_DOUBLE_EQ(my.u, 0.75);  // atan2 < 0 wraps to [0, 2 pi)
  EXPECT_DOUBLE_EQ(px.v, 0.5);
}

TEST(UvMapping, RoundTripsAndStaysInRange) {
  Rng rng(3, 0);
  for (int k = 0; k < 10000; ++k) {
    const double u = rng.uniform_double(), v = rng.uniform_double();
    const Vec3d d = direction_of_uv(u, v);
    EXPECT_NEAR(length(d), 1.0, 1e-12);
    const auto uv = uv_of_direction(d);
    ASSERT_GE(uv.u, 0.0);
    ASSERT_LT(uv.u, 1.0);
    EXPECT_NEAR(uv.v, v, 1e-7);
    if (v > 1e-6 && v < 1 - 1e-6) {  // u is undefined at the poles
      EXPECT_NEAR(uv.u, u, 1e-7);
    }
  }
}

TEST(UvMapping, FloatAndDoubleAgree) {
  Rng rng(4, 0);
  for (int k = 0; k < 1000; ++k) {
    const Vec3d d = direction_of_uv(rng.uniform_double(), rng.uniform_double());
    const auto a = uv_of_direction(d);
    const auto b = uv_of_direction(Vec3f(d));
    EXPECT_NEAR(a.v, b.v, 1e-5);
    if (std::abs(a.u - b.u) < 0.5) {  // else the two sit on both sides of the seam
      EXPECT_NEAR(a.u, b.u, 1e-5);
    }
  }
}

TEST(UvMapping, TheVectorisableDirectionIsTheSameMapping) {
  double worst = 0;
  for (int j = 0; j <= 256; ++j)
    for (int i = 0; i < 256; ++i) {
      const float u = static_cast<float>(i) / 256, v = static_cast<float>(j) / 256;
      const Vec3d exact = direction_of_uv(static_cast<double>(u), static_cast<double>(v));
      const Vec3f fast = direction_of_uv_fast(u, v);
      worst = std::max(worst, length(Vec3d(fast) - exact));
      // It maps back to (u, v), except at the poles (acos is ill-conditioned there, and u is not
      // unique) and the seam.
      if (j > 0 && j < 256) {
        const auto back = uv_of_direction(Vec3d(fast));
        EXPECT_NEAR(back.v, v, 1e-5) << i << " " << j;
        if (i > 0) {
          EXPECT_NEAR(back.u, u, 1e-5) << i << " " << j;
        }
      }
    }
  EXPECT_LT(worst, 1e-6);
}

TEST(UvMapping, TexelIndicesClampAtTheEnds) {
  int i, j;
  texel_of_uv(Uv<double>{0.999999, 1.0}, 16, i, j);
  EXPECT_EQ(i, 15);
  EXPECT_EQ(j, 15);
  texel_of_uv(Uv<double>{0.0, 0.0}, 16, i, j);
  EXPECT_EQ(i, 0);
  EXPECT_EQ(j, 0);
  texel_of_uv(Uv<double>{0.25, 0.5}, 16, i, j);
  EXPECT_EQ(i, 4);
  EXPECT_EQ(j, 8);
}

}  // namespace
}  // namespace vicinity
