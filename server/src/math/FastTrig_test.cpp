#include "math/FastTrig.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace vicinity {
namespace {

TEST(FastTrig, SinCosWithinFiveTenMillionthsOverMinusPiToPi) {
  double worst = 0;
  const int n = 200001;
  for (int k = 0; k < n; ++k) {
    const float x = static_cast<float>(-std::numbers::pi + 2 * std::numbers::pi * k / (n - 1));
    float s, c;
    sincos_pi(x, s, c);
    worst = std::max({worst, std::abs(s - std::sin(static_cast<double>(x))), std::abs(c - std::cos(static_cast<double>(x)))});
  }
  EXPECT_LT(worst, 5e-7);
  EXPECT_GT(worst, 0.0);  // a polynomial, not a call: it is not exact
}

TEST(FastTrig, KeyAnglesAndUnitLength) {
  float s, c;
  sincos_pi(0.f, s, c);
  EXPECT_EQ(s, 0.f);
  EXPECT_EQ(c, 1.f);
  sincos_pi(std::numbers::pi_v<float> / 2, s, c);
  EXPECT_NEAR(s, 1.f, 2e-7);
  EXPECT_NEAR(c, 0.f, 2e-7);
  sincos_pi(-std::numbers::pi_v<float>, s, c);
  EXPECT_NEAR(s, 0.f, 4e-7);
  EXPECT_NEAR(c, -1.f, 4e-7);
  for (float x = -3.1f; x < 3.1f; x += 0.01f) {
    sincos_pi(x, s, c);
    EXPECT_NEAR(s * s + c * c, 1.f, 1e-6f) << x;
  }
}

}  // namespace
}  // namespace vicinity
