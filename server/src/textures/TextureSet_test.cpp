#include "textures/TextureSet.h"

#include <gtest/gtest.h>
#include <half.h>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <vector>

#include "textures/Bilinear.h"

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

// Textures given as 8-bit values: ao = q / 255 with ao_max 1 and gamma 1 quantise back to q exactly.
using Texel8 = std::function<int(int i, int j)>;
TextureSet build8(int res, const std::vector<Texel8>& particles, int tolerance) {
  std::vector<float> ao;
  for (const Texel8& q : particles)
    for (int j = 0; j < res; ++j)
      for (int i = 0; i < res; ++i) ao.push_back(static_cast<float>(q(i, j)) / 255.f);
  TextureSet::Builder builder(res, particles.size(), 1.f, 1.f, tolerance);
  builder.add_rows(ao);
  return std::move(builder).finish();
}

// Max abs difference, in 8-bit steps, between lookups of particle k and its texels q at the
// res x res texel centres.
double max_error_at_centres(const TextureSet& set, std::size_t k, int res, const Texel8& q) {
  double worst = 0;
  for (int j = 0; j < res; ++j)
    for (int i = 0; i < res; ++i)
      worst = std::max(worst, std::abs(255.0 * set.lookup(k, (i + 0.5f) / static_cast<float>(res), (j + 0.5f) / static_cast<float>(res)) - q(i, j)));
  return worst;
}

// lookup() returns value * (1/255) in float: compared in steps, it may be off by float rounding.
constexpr double kStepRounding = 1e-3;

const Texel8 ramp_in_v = [](int, int j) { return 180 + 2 * j; };  // 180..210 over v: smooth
const Texel8 cosine_in_u = [](int i, int) {                        // periodic in u, across the seam
  return static_cast<int>(std::lround(200.0 + 12.0 * std::cos(2.0 * std::numbers::pi * (i + 0.5) / 16.0)));
};
const Texel8 step_in_u = [](int i, int) { return i < 8 ? 40 : 240; };  // sharp
const Texel8 constant_150 = [](int, int) { return 150; };

TEST(TextureSet, SmoothTexturesAreStoredAt4x4WithinTheTolerance) {
  // The ramp's 4x4 lookup is clamped above the first and below the last 4x4 centre, so it cannot
  // follow the ramp's ends exactly: the box filter is 3 steps off at j = 0 (mean of 180..186 is
  // 183), the least-squares level 2 steps.
  const TextureSet tight = build8(16, {ramp_in_v, cosine_in_u}, 1);
  EXPECT_EQ(tight.reduced_resolution(), 4);
  EXPECT_EQ(tight.resolution_of(0), 16);  // 2 > 1: full resolution
  const TextureSet set = build8(16, {ramp_in_v, cosine_in_u}, 2);
  ASSERT_EQ(set.resolution_of(0), 4);
  ASSERT_EQ(set.resolution_of(1), 4);
  const double ramp_error = max_error_at_centres(set, 0, 16, ramp_in_v);
  EXPECT_NEAR(ramp_error, 2.0, kStepRounding);
  EXPECT_LE(max_error_at_centres(set, 1, 16, cosine_in_u), 2 + kStepRounding);
  EXPECT_EQ(set.level_counts().reduced, 2u);
  EXPECT_EQ(set.level_counts().one + set.level_counts().full, 0u);
}

// A 4x4 level's lookup bends at every tap, so its rows have large second differences there and
// none between: the level choice's quick rejection (no 4x4 level can be within the tolerance)
// must not fire on such a texture, however curved, and it is kept at 4x4.
TEST(TextureSet, TheBilinearLookupOfACheckerboard4x4LevelIsStoredAt4x4) {
  const int grid[4][4] = {{40, 240, 40, 240}, {240, 40, 240, 40}, {40, 240, 40, 240}, {240, 40, 240, 40}};
  const Texel8 lookup_of_grid = [&](int i, int j) {
    const bilinear::Tap x = bilinear::tap_wrapped((static_cast<float>(i) + 0.5f) / 16.f, 4);
    const bilinear::Tap y = bilinear::tap_clamped((static_cast<float>(j) + 0.5f) / 16.f, 4);
    return static_cast<int>(std::lround(bilinear::blend(static_cast<float>(grid[y.i0][x.i0]), static_cast<float>(grid[y.i0][x.i1]),
                                                        static_cast<float>(grid[y.i1][x.i0]), static_cast<float>(grid[y.i1][x.i1]), x.w, y.w)));
  };
  const TextureSet set = build8(16, {lookup_of_grid}, 2);
  ASSERT_EQ(set.resolution_of(0), 4);
  EXPECT_LE(max_error_at_centres(set, 0, 16, lookup_of_grid), 2 + kStepRounding);
}

TEST(TextureSet, SharpTexturesStayAtFullResolution) {
  const TextureSet set = build8(16, {step_in_u}, 8);
  EXPECT_EQ(set.resolution_of(0), 16);
  EXPECT_LE(max_error_at_centres(set, 0, 16, step_in_u), kStepRounding);
  EXPECT_EQ(set.level_counts().full, 1u);
}

TEST(TextureSet, NearlyConstantTexturesAreStoredAsTheirMidrange) {
  const Texel8 wobble = [](int i, int j) { return 100 + (i + j) % 5; };  // 100..104: midrange 102, 2 off
  const TextureSet set = build8(16, {constant_150, wobble}, 2);
  EXPECT_EQ(set.resolution_of(0), 1);
  EXPECT_EQ(set.resolution_of(1), 1);
  EXPECT_NEAR(255.0 * set.lookup(0, 0.3f, 0.8f), 150.0, kStepRounding);
  EXPECT_NEAR(255.0 * set.lookup(1, 0.7f, 0.1f), 102.0, kStepRounding);
  EXPECT_LE(max_error_at_centres(set, 1, 16, wobble), 2 + kStepRounding);
  // One step less and the wobble no longer fits one value (2 > 1): it goes to 4x4 or full.
  EXPECT_NE(build8(16, {wobble}, 1).resolution_of(0), 1);
}

TEST(TextureSet, ToleranceZeroLooksUpExactlyLikeFullResolution) {
  const std::vector<Texel8> particles = {ramp_in_v, cosine_in_u, step_in_u, constant_150,
                                         [](int i, int j) { return (i * 37 + j * 11) % 256; }};
  const TextureSet exact = build8(16, particles, 0), full = build8(16, particles, -1);
  EXPECT_EQ(exact.level_counts().one, 1u);   // only the constant
  EXPECT_EQ(exact.level_counts().full, 4u);  // smooth ones too: 0 steps allows no 4x4 level
  EXPECT_EQ(full.level_counts().one, 0u);
  for (std::size_t k = 0; k < particles.size(); ++k)
    for (int s = 0; s <= 40; ++s)
      for (int t = 0; t <= 40; ++t) {
        const float u = static_cast<float>(s) / 40.f, v = static_cast<float>(t) / 40.f;
        EXPECT_EQ(exact.lookup(k, u, v), full.lookup(k, u, v)) << k << " at " << u << "," << v;
      }
}

TEST(TextureSet, WrapsInUAndClampsInVAtEveryLevel) {
  // cosine_in_u stored at 4x4 (tolerance 3), at full resolution (-1) and at one value (40).
  for (int tolerance : {3, -1, 40}) {
    const TextureSet set = build8(16, {cosine_in_u}, tolerance);
    const int r = set.resolution_of(0);
    EXPECT_EQ(r, tolerance == 3 ? 4 : tolerance < 0 ? 16 : 1);
    for (int b = 0; b < r; ++b) {
      const float v = (static_cast<float>(b) + 0.5f) / static_cast<float>(r);
      // Texel values at this level, read back at their centres.
      const float first = set.lookup(0, 0.5f / static_cast<float>(r), v);
      const float last = set.lookup(0, 1.f - 0.5f / static_cast<float>(r), v);
      // The seam (u = 0 and u = 1) is half way between the last column and the first.
      EXPECT_NEAR(set.lookup(0, 0.f, v), 0.5f * (first + last), 1e-6f) << r;
      EXPECT_NEAR(set.lookup(0, 1.f, v), 0.5f * (first + last), 1e-6f) << r;
      EXPECT_NEAR(set.lookup(0, 0.25f / static_cast<float>(r), v), 0.75f * first + 0.25f * last, 1e-6f) << r;
    }
    if (r > 1) {  // it does vary in u
      EXPECT_GT(std::abs(set.lookup(0, 0.f, 0.5f) - set.lookup(0, 0.5f, 0.5f)), 20.f / 255);
    }
    // Clamped in v: above the first row's centres and below the last row's, lookups are constant.
    for (float u : {0.f, 0.1f, 0.55f, 0.99f}) {
      const float top = set.lookup(0, u, 0.5f / static_cast<float>(r)), bottom = set.lookup(0, u, 1.f - 0.5f / static_cast<float>(r));
      EXPECT_EQ(set.lookup(0, u, 0.f), top) << r;
      EXPECT_EQ(set.lookup(0, u, 0.25f / static_cast<float>(r)), top) << r;
      EXPECT_EQ(set.lookup(0, u, 1.f), bottom) << r;
    }
  }
}

TEST(TextureSet, MemoryAccountingMatchesTheLayout) {
  // 300 particles, two blocks of 256: constant, smooth and sharp in turn.
  std::vector<Texel8> particles;
  for (int k = 0; k < 300; ++k) particles.push_back(k % 3 == 0 ? constant_150 : k % 3 == 1 ? cosine_in_u : step_in_u);
  const TextureSet set = build8(16, particles, 3);
  EXPECT_EQ(set.level_counts().one, 100u);
  EXPECT_EQ(set.level_counts().reduced, 100u);
  EXPECT_EQ(set.level_counts().full, 100u);
  // Texels 100 x 1 + 100 x 16 + 100 x 256, then per particle 1 byte of resolution and 2 of offset,
  // and 8 bytes per block of 256 particles.
  EXPECT_EQ(set.memory_bytes(), 100u * 1 + 100u * 16 + 100u * 256 + 300u * 3 + 2u * 8);
  EXPECT_EQ(set.full_resolution_bytes(), 300u * 256 + 300u * 3 + 2u * 8);
  // Offsets across the block boundary: every particle looks up its own texture.
  for (std::size_t k = 0; k < particles.size(); ++k)
    EXPECT_LE(max_error_at_centres(set, k, 16, particles[k]), 3 + kStepRounding) << k;
  EXPECT_EQ(build8(16, particles, -1).memory_bytes(), set.full_resolution_bytes());

  // 32x32: the reduced level is 8x8 and a block holds 64 particles (63 x 1024 bytes fit 16 bits).
  const Texel8 wide = [](int i, int) { return static_cast<int>(std::lround(200.0 + 12.0 * std::cos(2.0 * std::numbers::pi * (i + 0.5) / 32.0))); };
  const TextureSet big = build8(32, std::vector<Texel8>(70, wide), 3);
  EXPECT_EQ(big.reduced_resolution(), 8);
  EXPECT_EQ(big.level_counts().reduced, 70u);
  EXPECT_EQ(big.memory_bytes(), 70u * 64 + 70u * 3 + 2u * 8);
  EXPECT_LE(max_error_at_centres(big, 69, 32, wide), 3 + kStepRounding);
}

// More texels than one 4 MiB slab holds: every particle still finds its own texels across the
// slab boundaries, and the slabs waste at most one block's bytes each.
TEST(TextureSet, LargeSetsSpanSlabsAndEveryParticleKeepsItsTexels) {
  const std::size_t count = 20000;  // 20000 x 256 = 5.1 MB at full resolution: two slabs
  std::vector<float> ao(count * 256);
  for (std::size_t p = 0; p < count; ++p)
    for (std::size_t t = 0; t < 256; ++t) ao[p * 256 + t] = static_cast<float>((p * 7 + t) % 256) / 255.f;
  TextureSet::Builder builder(16, count, 1.f, 1.f, -1);
  builder.add_rows(std::span(ao).first(1000 * 256));  // uneven chunks
  builder.add_rows(std::span(ao).subspan(1000 * 256));
  const TextureSet set = std::move(builder).finish();
  ASSERT_EQ(set.size(), count);
  for (std::size_t p = 0; p < count; p += 13)
    for (int t : {0, 17, 255}) {
      const float u = (static_cast<float>(t % 16) + 0.5f) / 16.f, v = (static_cast<float>(t / 16) + 0.5f) / 16.f;
      ASSERT_EQ(std::lround(set.lookup(p, u, v) * 255.f), static_cast<long>((p * 7 + static_cast<std::size_t>(t)) % 256)) << p;
    }
  const std::size_t exact = set.full_resolution_bytes();
  EXPECT_GE(set.memory_bytes(), exact);
  EXPECT_LE(set.memory_bytes(), exact + 2 * 256 * 256);  // at most one block's bytes per slab boundary
}

// Half bit patterns (a version 2 file's rows, sign = inside flag) and float rows give the same set:
// the float path rounds to half first, so a live bake's set equals its file's.
TEST(TextureSet, HalfRowsAndFloatRowsGiveTheSameTexels) {
  const std::size_t count = 300;
  std::vector<float> ao(count * 256);
  std::vector<std::uint16_t> bits(ao.size());
  for (std::size_t k = 0; k < ao.size(); ++k) {
    ao[k] = 0.8f * static_cast<float>(std::sin(0.37 * static_cast<double>(k)) * 0.5 + 0.5) * static_cast<float>(k % 3 != 0);
    bits[k] = static_cast<std::uint16_t>(half(ao[k]).bits() | (k % 5 == 0 ? 0x8000u : 0u));  // inside bits are ignored
  }
  const float ao_max = *std::max_element(ao.begin(), ao.end());
  for (int tolerance : {-1, 0, 1, 3}) {
    TextureSet::Builder from_float(16, count, 2.f, ao_max, tolerance), from_half(16, count, 2.f, ao_max, tolerance);
    from_float.add_rows(ao);
    from_half.add_half_rows(bits);
    const TextureSet a = std::move(from_float).finish(), b = std::move(from_half).finish();
    ASSERT_EQ(a.memory_bytes(), b.memory_bytes()) << tolerance;
    for (std::size_t p = 0; p < count; ++p) {
      ASSERT_EQ(a.resolution_of(p), b.resolution_of(p));
      for (float u : {0.03f, 0.5f, 0.97f})
        for (float v : {0.02f, 0.51f, 0.99f}) ASSERT_EQ(a.lookup(p, u, v), b.lookup(p, u, v)) << p;
    }
  }
  // The quantisation is the one of before on the half-rounded value: sqrt(v / max) * 255, rounded.
  TextureSet::Builder one(1, 1, 2.f, 1.f, -1);
  one.add_half_rows(std::vector<std::uint16_t>{half(0.25f).bits()});
  EXPECT_EQ(std::move(one).finish().lookup(0, 0.5f, 0.5f), 128.f / 255.f);
}

// Compact storage keeps what full storage keeps at 16x16 as the rounded 2x2 box filter of its
// 8-bit texels at 8x8, looked up bilinearly at 8x8; the 1x1 and 4x4 levels are untouched, and a
// resolution without a compact level (odd, or below 8) stays at full resolution.
TEST(TextureSet, CompactStorageKeepsTheBoxFilterOfFullResolutionTexturesAtHalfResolution) {
  constexpr int kRes = 16;
  std::vector<float> ao;
  const auto add = [&](const std::function<float(int, int)>& f) {
    for (int j = 0; j < kRes; ++j)
      for (int i = 0; i < kRes; ++i) ao.push_back(f(i, j));
  };
  add([](int i, int j) { return ((i * 7 + j * 13) % 17) / 16.f; });  // sharp: full resolution
  add([](int, int) { return 0.4f; });                                // constant: one texel
  add([](int i, int) { return 0.5f + 0.05f * std::cos(2 * std::numbers::pi_v<float> * (i + 0.5f) / kRes); });  // smooth: 4x4
  float ao_max = 0;
  for (const float v : ao) ao_max = std::max(ao_max, v);
  const auto build_as = [&](TextureStorage storage) {
    TextureSet::Builder builder(kRes, 3, 1.f, ao_max, 8, storage);
    builder.add_rows(ao);
    return std::move(builder).finish();
  };
  const TextureSet full = build_as(TextureStorage::kFull), compact = build_as(TextureStorage::kCompact);
  ASSERT_EQ(full.resolution_of(0), kRes);
  ASSERT_EQ(full.resolution_of(1), 1);
  ASSERT_EQ(full.resolution_of(2), 4);
  ASSERT_EQ(compact.compact_resolution(), 8);
  EXPECT_EQ(compact.resolution_of(0), 8);
  EXPECT_EQ(compact.level_counts().compact, 1u);
  EXPECT_EQ(compact.level_counts().full, 0u);
  for (int b = 0; b < 8; ++b)
    for (int a = 0; a < 8; ++a) {
      const std::uint8_t* t = full.texels(0);
      const int sum = t[2 * b * kRes + 2 * a] + t[2 * b * kRes + 2 * a + 1] + t[(2 * b + 1) * kRes + 2 * a] + t[(2 * b + 1) * kRes + 2 * a + 1];
      EXPECT_EQ(compact.texels(0)[b * 8 + a], (sum + 2) / 4) << a << "," << b;
      // At an 8x8 texel centre the lookup is that texel, wrapped in u like every level.
      EXPECT_FLOAT_EQ(compact.lookup(0, (a + 0.5f) / 8, (b + 0.5f) / 8), compact.texels(0)[b * 8 + a] / 255.f);
    }
  for (std::size_t k : {1u, 2u}) {
    EXPECT_EQ(compact.resolution_of(k), full.resolution_of(k)) << k;
    EXPECT_EQ(compact.lookup(k, 0.3f, 0.6f), full.lookup(k, 0.3f, 0.6f)) << k;
  }
  EXPECT_EQ(compact.memory_bytes() + (kRes * kRes - 64), full.memory_bytes());

  for (const int res : {5, 6}) {  // no compact level: odd, and below 8
    EXPECT_EQ(TextureSet::compact_resolution_for(res), 0);
    std::vector<float> rows(static_cast<std::size_t>(res * res));
    for (std::size_t k = 0; k < rows.size(); ++k) rows[k] = static_cast<float>(k % 5) / 4.f;
    TextureSet::Builder builder(res, 1, 1.f, 1.f, -1, TextureStorage::kCompact);
    builder.add_rows(rows);
    EXPECT_EQ(std::move(builder).finish().resolution_of(0), res);
  }
  // NaN and infinite texels (a damaged file) store and look up finite, in [0, 1], compact too.
  {
    std::vector<float> bad(static_cast<std::size_t>(kRes * kRes), 0.5f);
    bad[3] = std::numeric_limits<float>::quiet_NaN();
    bad[40] = std::numeric_limits<float>::infinity();
    bad[41] = -std::numeric_limits<float>::infinity();
    TextureSet::Builder builder(kRes, 1, 2.f, 1.f, 1, TextureStorage::kCompact);
    builder.add_rows(bad);
    const TextureSet set = std::move(builder).finish();
    for (int k = 0; k <= 20; ++k) {
      const float value = set.lookup(0, static_cast<float>(k) / 20, static_cast<float>(20 - k) / 20);
      EXPECT_TRUE(std::isfinite(value) && value >= 0.f && value <= 1.f) << k << ": " << value;
    }
  }
  EXPECT_EQ(texture_storage_from_name("compact"), TextureStorage::kCompact);
  EXPECT_EQ(texture_storage_from_name("full"), TextureStorage::kFull);
  EXPECT_FALSE(texture_storage_from_name("8x8").has_value());
}

TEST(TextureSet, NoReducedLevelBelow16x16) {
  const TextureSet set = build8(8, {[](int i, int) { return 100 + 2 * i; }}, 6);  // midrange 7 off
  EXPECT_EQ(set.reduced_resolution(), 0);
  EXPECT_EQ(set.resolution_of(0), 8);
}

// Baked direct light: a second plane, always at full resolution, linear (no gamma), quantised by
// its own maximum; the AO plane and its adaptive levels are exactly as without it.
TEST(TextureSet, LightPlaneIsLinearFullResolutionAndCounted) {
  const int res = 16;
  const std::size_t count = 3;
  std::vector<float> ao(count * 256, 0.5f), light(count * 256);
  for (std::size_t k = 0; k < light.size(); ++k) light[k] = 2.f * static_cast<float>(k % 256) / 255.f;  // max 2
  TextureSet::Builder plain(res, count, 2.f, 0.5f, 1);
  plain.add_rows(ao);
  const TextureSet a = std::move(plain).finish();
  TextureSet::Builder with(res, count, 2.f, 0.5f, 1);
  with.enable_light(2.f);
  with.add_rows(ao, light);
  const TextureSet b = std::move(with).finish();
  EXPECT_FALSE(a.has_light());
  ASSERT_TRUE(b.has_light());
  // The AO plane is constant, so it is kept as one value both times; the light plane is not reduced.
  EXPECT_EQ(b.level_counts().one, count);
  EXPECT_EQ(b.resolution_of(0), 1);
  EXPECT_EQ(b.memory_bytes(), a.memory_bytes() + count * 256);
  EXPECT_EQ(b.full_resolution_bytes(), a.full_resolution_bytes() + count * 256);
  for (std::size_t p = 0; p < count; ++p) EXPECT_EQ(a.lookup(p, 0.3f, 0.6f), b.lookup(p, 0.3f, 0.6f));
  // At texel centres: the linear value within half an 8-bit step of its own maximum (no gamma:
  // with gamma 2 the value at texel 64 would come back near 2 * sqrt(64 / 255) = 1.0, not 0.5).
  for (int j = 0; j < res; ++j)
    for (int i = 0; i < res; ++i)
      EXPECT_NEAR(b.lookup_light(1, (i + 0.5f) / res, (j + 0.5f) / res), light[256 + static_cast<std::size_t>(j * res + i)],
                  0.5f * 2.f / 255.f + 1e-6f);
  // Bilinear, wrapped in u and clamped in v, like lookup(): half way between texels 15 and 0 of row 0.
  EXPECT_NEAR(b.lookup_light(0, 0.f, 0.5f / res), 0.5f * (light[15] + light[0]), 2.f / 255.f);
  EXPECT_NEAR(b.lookup_light(0, 0.5f / res, 0.f), light[0], 1.f / 255.f);
  EXPECT_FLOAT_EQ(b.light_max(), 2.f);
}

TEST(TextureSet, AllDarkLightStaysZero) {
  std::vector<float> ao(256, 1.f), light(256, 0.f);
  TextureSet::Builder builder(16, 1, 2.f, 1.f, 1);
  builder.enable_light(0.f);
  builder.add_rows(ao, light);
  const TextureSet set = std::move(builder).finish();
  EXPECT_EQ(set.lookup_light(0, 0.4f, 0.4f), 0.f);
}

}  // namespace
}  // namespace vicinity
