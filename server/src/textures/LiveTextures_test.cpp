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

TEST(LiveTextures, PartialTexturesSayWhichLookupsAreFinal) {
  LiveTextures t(2, 4, 2, 1.f, 1.f);
  t.publish_estimate(0, std::vector<float>(4, 0.5f));
  std::vector<float> ao(16, 1.f);  // only the masked values are read
  std::vector<std::uint64_t> mask(1, 0);
  for (const int k : {5, 6, 9, 10}) mask[0] |= std::uint64_t{1} << k;  // texels (1..2, 1..2)
  t.publish_partial(0, ao, mask);
  ASSERT_EQ(t.level(0), LiveTextures::Level::partial);
  EXPECT_EQ(t.exact_texels(0)[0], mask[0]);
  const LiveTextures::Sampler s = t.sampler();
  std::uint32_t missing = 0;
  // uv (0.5, 0.5) reads texels (1, 1), (2, 1), (1, 2) and (2, 2): all final.
  EXPECT_NEAR(s.lookup(0, 0.5f, 0.5f, &missing), 1.f, 1e-6f);
  EXPECT_EQ(missing, LiveTextures::kExact);
  // uv (0.125, 0.125) reads texel (0, 0) and its neighbours, which show the estimate's 0.5.
  EXPECT_NEAR(s.lookup(0, 0.125f, 0.125f, &missing), 0.5f, 1.f / 255);
  EXPECT_EQ(missing, 0u);
  // Between the two: texel (1, 1) is final, (0, 1) is not.
  s.lookup(0, 0.3f, 0.375f, &missing);
  EXPECT_EQ(missing, 4u);  // the footprint starts at texel (0, 1)
  // A texture-less particle and an estimate: never final.
  s.lookup(1, 0.5f, 0.5f, &missing);
  EXPECT_EQ(missing, 5u);

  // More texels, then the whole texture: every lookup final.
  mask[0] = std::uint64_t{1} << 4;
  ao[4] = 0.25f;
  t.publish_partial(0, ao, mask);
  EXPECT_EQ(t.exact_texels(0)[0], (std::uint64_t{1} << 4) | (std::uint64_t{1} << 5) | (std::uint64_t{1} << 6) |
                                      (std::uint64_t{1} << 9) | (std::uint64_t{1} << 10));
  EXPECT_NEAR(t.sampler().lookup(0, 0.125f, 0.375f), 0.25f, 1.f / 255);  // texel (0, 1)'s centre
  t.publish_full(0, std::vector<float>(16, 0.75f));
  EXPECT_EQ(t.level(0), LiveTextures::Level::full);
  EXPECT_NEAR(t.sampler().lookup(0, 0.125f, 0.125f, &missing), 0.75f, 1.f / 255);
  EXPECT_EQ(missing, LiveTextures::kExact);
  // A partial publish after the full texture changes nothing.
  t.publish_partial(0, ao, mask);
  EXPECT_EQ(t.level(0), LiveTextures::Level::full);
}

TEST(LiveTextures, AStandInIsShownButNoneOfItsTexelsIsFinal) {
  LiveTextures t(2, 4, 2, 1.f, 1.f);
  std::vector<float> stand_in(16, 0.5f);
  stand_in[5] = 1.f;
  t.publish_provisional(0, stand_in);
  ASSERT_EQ(t.level(0), LiveTextures::Level::partial);
  EXPECT_EQ(t.exact_texels(0)[0], 0u);
  const LiveTextures::Sampler s = t.sampler();
  std::uint32_t missing = LiveTextures::kExact;
  // Its values are shown (its brightest sets the gain) ...
  EXPECT_NEAR(s.lookup(0, 0.375f, 0.375f, &missing), 1.f, 1.f / 255);  // texel (1, 1)
  EXPECT_NE(missing, LiveTextures::kExact);  // ... and still to bake
  EXPECT_NEAR(s.lookup(0, 0.875f, 0.875f), 0.5f, 1.f / 255);
  EXPECT_EQ(s.lookup(1, 0.5f, 0.5f), 1.f) << "a particle with nothing shows the mean of estimates and textures, not of stand-ins";
  // The bake's texels replace it where they are final; a stand-in never replaces anything.
  std::vector<float> baked(16, 0.25f);
  std::vector<std::uint64_t> mask(1, std::uint64_t{1} << 5);
  t.publish_partial(0, baked, mask);
  EXPECT_EQ(t.exact_texels(0)[0], mask[0]);
  EXPECT_NEAR(t.sampler().lookup(0, 0.375f, 0.375f), 0.25f, 1.f / 255);
  EXPECT_NEAR(t.sampler().lookup(0, 0.875f, 0.875f), 0.5f, 1.f / 255);
  t.publish_provisional(0, std::vector<float>(16, 0.f));
  EXPECT_NEAR(t.sampler().lookup(0, 0.875f, 0.875f), 0.5f, 1.f / 255);
  t.publish_estimate(1, std::vector<float>(4, 0.75f));
  t.publish_provisional(1, std::vector<float>(16, 0.f));
  EXPECT_EQ(t.level(1), LiveTextures::Level::estimate);
}

TEST(LiveTextures, MemoryIsOneLevelByteBothTexturesAndTheMask) {
  EXPECT_EQ(LiveTextures::bytes_for(1000, 16, 4), 1000u * (1 + 256 + 16 + 32));
  EXPECT_EQ(LiveTextures(10, 16, 4, 2.f, 1.f).memory_bytes(), 10u * 305);
}

}  // namespace
}  // namespace vicinity
