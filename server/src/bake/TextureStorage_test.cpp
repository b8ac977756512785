// The storages of baked textures (textures/TextureSet.h) on an analytic scene: many copies of the
// two-sphere configuration whose AO is known in closed form, baked for real. Codebook storage must
// store the copies of one texture as one codeword, and that codeword, the mean of their noisy
// bakes, must be closer to the analytic AO than each copy's own texels; compact storage stays
// within its box filter's error.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "bake/BakeTesting.h"
#include "textures/TextureSet.h"

namespace vicinity {
namespace {

constexpr int kRes = 16;
constexpr int kPairs = 24;

// kPairs copies of a unit sphere with a unit occluder 3 above it, 40 apart (a neighbour pair
// subtends sin^2 = 1/1600: below a thousandth of visibility).
Scene pairs() {
  std::vector<std::array<double, 4>> balls;
  for (int k = 0; k < kPairs; ++k) {
    balls.push_back({40.0 * k, 0, 0, 1});
    balls.push_back({40.0 * k, 0, 3, 1});
  }
  return testing::spheres(balls);
}

// RMS, in 8-bit steps after the set's gamma and quantisation, of particle k's lookups at the texel
// centres against the analytic texels of the lower sphere (where the analytic form holds).
double rms_against_analytic(const TextureSet& set, std::size_t k, float gamma, float ao_max) {
  double squared = 0;
  int checked = 0;
  for (int j = 0; j < kRes; ++j)
    for (int i = 0; i < kRes; ++i) {
      const double expected = testing::expected_texel(i, j, kRes, Vec3d{0, 0, 3}, 1.0);
      if (expected < 0) continue;
      const double steps = 255.0 * std::pow(expected / ao_max, 1.0 / gamma);
      const double got = 255.0 * set.lookup(k, (i + 0.5f) / kRes, (j + 0.5f) / kRes);
      squared += (got - steps) * (got - steps);
      ++checked;
    }
  return std::sqrt(squared / std::max(checked, 1));
}

TEST(TextureStorage, CopiesOfAnAnalyticSceneShareACodewordCloserToTheExactAoThanEachBake) {
  BakeSettings s;
  s.samples = 49;
  s.resolution = kRes;
  const testing::Baked b = testing::bake_all(pairs(), s);
  const float ao_max = b.result.ao_max, gamma = s.gamma;
  const auto build = [&](TextureStorage storage) {
    TextureSet::Builder builder(kRes, 2 * kPairs, gamma, ao_max, 1, storage);
    builder.set_bake_samples(s.samples);
    builder.add_rows(b.ao);
    return std::move(builder).finish();
  };
  const TextureSet full = build(TextureStorage::kFull), codebook = build(TextureStorage::kCodebook),
                   compact = build(TextureStorage::kCompact);
  double own = 0, shared = 0, boxed = 0;
  int words = 0;
  for (int k = 0; k < kPairs; ++k) {
    const std::size_t lower = static_cast<std::size_t>(2 * k);
    ASSERT_EQ(full.resolution_of(lower), kRes) << "the lower sphere's texture varies: full resolution";
    words += codebook.is_codeword(lower);
    own += rms_against_analytic(full, lower, gamma, ao_max) / kPairs;
    shared += rms_against_analytic(codebook, lower, gamma, ao_max) / kPairs;
    boxed += rms_against_analytic(compact, lower, gamma, ao_max) / kPairs;
  }
  EXPECT_GE(words, kPairs - 2) << "the copies of one texture are one codeword";
  // Each bake's own texels carry S = 49 rays of noise; a codeword averages about 24 of them.
  EXPECT_GT(own, 1.0);
  EXPECT_LT(shared, 0.6 * own) << "own " << own << ", codeword " << shared;
  // The box filter averages 4 texels' noise and blurs the occluder's disc edge a little.
  EXPECT_LT(boxed, own) << "own " << own << ", compact " << boxed;
}

}  // namespace
}  // namespace vicinity
