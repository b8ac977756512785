#include "textures/LiveTextures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace vicinity {
namespace {

TEST(LiveTextures, LevelsReplaceEachOtherOnlyUpwards) {
  LiveTextures t(3, 4, 2, 1.f, 1.f);  // gamma 1: values stay linear
  EXPECT_EQ(t.level(0), LiveTextures::Level::none);
  // Nothing published: every particle shows 1 (no darkening without data).
  EXPECT_EQ(t.sampler().lookup(0, 0.5f, 0.5f), 1.f);

  t.publish_estimate(0, std::vector<float>(4, 0.5f));
  EXPECT_EQ(t.level(0), LiveTextures::Level::estimate);
  // The brightest value so far (0.5) maps to 1, like TextureSet's quantisation by its maximum.
  EXPECT_FLOAT_EQ(t.sampler().lookup(0, 0.2f, 0.7f), 1.f);
  // A particle without a texture shows the mean of those with one.
  EXPECT_NEAR(t.sampler().lookup(2, 0.5f, 0.5f), 1.f, 1e-6);

  std::vector<float> full(16, 0.25f);
  full[0] = 1.f;
  t.publish_full(1, full);
  const LiveTextures::Sampler s = t.sampler();
  EXPECT_EQ(t.level(1), LiveTextures::Level::full);
  EXPECT_NEAR(s.lookup(0, 0.2f, 0.7f), 0.5f, 1.f / 255);  // the max is now 1: the estimate's 0.5 shows as 0.5
  // Texel (1, 1)'s centre of the 4x4 texture is uv (0.375, 0.375): exactly 0.25 there.
  EXPECT_NEAR(s.lookup(1, 0.375f, 0.375f), 0.25f, 1.f / 255);
  EXPECT_NEAR(s.lookup(1, 0.125f, 0.125f), 1.f, 1.f / 255);  // texel (0, 0)

  // A later estimate of a particle with its full texture changes nothing.
  t.publish_estimate(1, std::vector<float>(4, 0.f));
  EXPECT_EQ(t.level(1), LiveTextures::Level::full);
  EXPECT_NEAR(t.sampler().lookup(1, 0.375f, 0.375f), 0.25f, 1.f / 255);
}

TEST(LiveTextures, GammaAndOutOfRangeValuesGiveFiniteFactors) {
  LiveTextures t(2, 2, 1, 2.f, 1.f);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  t.publish_full(0, std::vector<float>{0.25f, 1.f, nan, -3.f});
  t.publish_estimate(1, std::vector<float>{inf});
  const LiveTextures::Sampler s = t.sampler();
  for (float u : {0.f, 0.25f, 0.5f, 0.99f})
    for (float v : {0.f, 0.3f, 1.f}) {
      const float a = s.lookup(0, u, v), b = s.lookup(1, u, v);
      EXPECT_TRUE(std::isfinite(a) && a >= 0.f && a <= 1.f) << a;
      EXPECT_TRUE(std::isfinite(b) && b >= 0.f && b <= 1.f) << b;
    }
  EXPECT_NEAR(s.lookup(0, 0.25f, 0.25f), 0.5f, 1.f / 255);  // sqrt(0.25) at texel (0, 0)'s centre
}

TEST(LiveTextures, MemoryIsOneLevelByteAndBothTextures) {
  EXPECT_EQ(LiveTextures::bytes_for(1000, 16, 4), 1000u * (1 + 256 + 16));
  EXPECT_EQ(LiveTextures(10, 16, 4, 2.f, 1.f).memory_bytes(), 10u * 273);
}

}  // namespace
}  // namespace vicinity
