#include "textures/TextureSet.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace vicinity {
namespace {

TextureSet build(int res, const std::vector<float>& ao, float gamma = 1.f, int tolerance = -1) {
  const std::size_t count = ao.size() / static_cast<std::size_t>(res * res);
  float ao_max = 0;
  for (float v : ao) ao_max = std::max(ao_max, v);
  TextureSet::Builder builder(res, count, gamma, ao_max, tolerance);
  builder.add_rows(ao);
  return std::move(builder).finish();
}

TEST(TextureSet, TexelCentresReturnTheirValues) {
  std::vector<float> ao(16);
  for (int k = 0; k < 16; ++k) ao[static_cast<std::size_t>(k)] = static_cast<float>(k) / 15.f;  // 4x4
  const TextureSet set = build(4, ao);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i)
      EXPECT_NEAR(set.lookup(0, (i + 0.5f) / 4, (j + 0.5f) / 4), ao[static_cast<std::size_t>(j * 4 + i)], 0.5f / 255) << i << "," << j;
}

TEST(TextureSet, BilinearWrapsInUAndClampsInV) {
  std::vector<float> ao(16, 0.f);
  ao[0 * 4 + 0] = 1.f;  // texel (0, 0)
  const TextureSet set = build(4, ao);
  // Half way between texel 3 and texel 0 of row 0 (across the seam): half of texel 0's value.
  EXPECT_NEAR(set.lookup(0, 0.0f, 0.125f), 0.5f, 1e-6f);
  EXPECT_NEAR(set.lookup(0, 1.0f, 0.125f), 0.5f, 1e-6f);
  // Above the first row's centres v is clamped: the same as at the centre row.
  EXPECT_NEAR(set.lookup(0, 0.125f, 0.0f), 1.f, 1e-6f);
  EXPECT_NEAR(set.lookup(0, 0.125f, 0.25f), 0.5f, 1e-6f);  // between rows 0 and 1
}

TEST(TextureSet, GammaAndQuantisationByTheSetMaximum) {
  const std::vector<float> ao = {0.25f, 0.25f, 0.25f, 0.25f, 0.64f, 0.64f, 0.64f, 0.64f};  // two 2x2 particles
  const TextureSet set = build(2, ao, 2.f);
  EXPECT_NEAR(set.lookup(1, 0.25f, 0.25f), 1.f, 1e-6f);                      // the maximum -> 255
  EXPECT_NEAR(set.lookup(0, 0.25f, 0.25f), std::sqrt(0.25f) / std::sqrt(0.64f), 0.5f / 255);
}

TEST(TextureSet, AllZeroSetStaysZeroAndFinite) {
  const TextureSet set = build(4, std::vector<float>(32, 0.f), 2.f);
  EXPECT_EQ(set.lookup(1, 0.3f, 0.7f), 0.f);
}

TEST(TextureSet, ConstantTexturesAreStoredAsOneTexel) {
  std::vector<float> ao(3 * 256, 0.5f);
  for (int k = 0; k < 256; ++k) ao[256 + static_cast<std::size_t>(k)] = 0.5f + 0.4f * static_cast<float>(k % 16) / 15.f;
  const TextureSet set = build(16, ao, 1.f, 0);
  EXPECT_EQ(set.resolution_of(0), 1);
  EXPECT_EQ(set.resolution_of(1), 16);
  EXPECT_EQ(set.resolution_of(2), 1);
  EXPECT_NEAR(set.lookup(2, 0.9f, 0.1f), 0.5f / 0.9f, 0.5f / 255);
  EXPECT_LT(set.memory_bytes(), set.full_resolution_bytes());
}

}  // namespace
}  // namespace vicinity
