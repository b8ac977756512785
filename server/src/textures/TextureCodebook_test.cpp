// TextureCodebook tests: the noise model, codewords for textures that share one up to noise and
// none for unique ones, and TextureSet's codebook storage built from them: levels, lookups,
// memory, the light plane, and the same set on one thread as on many.
#include "textures/TextureCodebook.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "math/Rng.h"
#include "textures/TextureSet.h"

namespace vicinity {
namespace {

constexpr int kRes = 16, kTexels = kRes * kRes;

TEST(TextureCodebook, NoiseFollowsTheBinomialModelAndIsAtLeastTwoSteps) {
  const std::array<float, 256> s49 = texture_codebook::texel_noise(49, 2.f, 1.f), s784 = texture_codebook::texel_noise(784, 2.f, 1.f);
  for (int v = 0; v < 256; ++v) {
    ASSERT_TRUE(std::isfinite(s49[static_cast<std::size_t>(v)]) && s49[static_cast<std::size_t>(v)] >= 2.f) << v;
    ASSERT_LE(s784[static_cast<std::size_t>(v)], s49[static_cast<std::size_t>(v)]) << v;
  }
  // v = 128 stands for p = (128 / 255)^2 = 0.252; sqrt(p (1 - p) / 49) = 0.0620 linear, times
  // dv/dp = 255 / (2 sqrt(p)) = 254.0: 15.75 steps.
  EXPECT_NEAR(s49[128], 15.75f, 0.05f);
  EXPECT_NEAR(s784[128], 15.75f / 4.f, 0.02f);
}

// Three textures every particle of a "lattice" shares, each copy with noise of up to 3 steps.
std::vector<std::uint8_t> prototype(int kind) {
  std::vector<std::uint8_t> t(kTexels);
  for (int j = 0; j < kRes; ++j)
    for (int i = 0; i < kRes; ++i) {
      int value = 0;
      if (kind == 0) value = 60 + 10 * j;                                               // a gradient in latitude
      else if (kind == 1) value = (i / 4 + j / 4) % 2 == 0 ? 220 : 90;                  // blocks
      else value = (std::abs(i - 8) <= 1 && std::abs(j - 8) <= 1) ? 30 : 200;            // a contact spot
      t[static_cast<std::size_t>(j * kRes + i)] = static_cast<std::uint8_t>(value);
    }
  return t;
}

struct Scene {
  std::vector<std::vector<std::uint8_t>> textures;
  std::vector<int> kind;  // 0..2 a prototype's copy, -1 unique
};
Scene lattice_like(int copies, int unique) {
  Scene s;
  Rng rng(5);
  for (int c = 0; c < copies; ++c)
    for (int kind = 0; kind < 3; ++kind) {
      std::vector<std::uint8_t> t = prototype(kind);
      for (std::uint8_t& v : t) v = static_cast<std::uint8_t>(std::clamp(int{v} + static_cast<int>(rng.next_u32() % 7) - 3, 0, 255));
      s.textures.push_back(std::move(t));
      s.kind.push_back(kind);
    }
  for (int u = 0; u < unique; ++u) {
    std::vector<std::uint8_t> t(kTexels);
    for (std::uint8_t& v : t) v = static_cast<std::uint8_t>(rng.next_u32() % 256);
    s.textures.push_back(std::move(t));
    s.kind.push_back(-1);
  }
  return s;
}

TEST(TextureCodebook, TexturesSharingOneUpToNoiseGetItsCodewordAndUniqueOnesNone) {
  const Scene scene = lattice_like(64, 8);
  std::vector<const std::uint8_t*> pointers;
  for (const auto& t : scene.textures) pointers.push_back(t.data());
  const texture_codebook::Codebook book = texture_codebook::build_codebook(pointers, kTexels, texture_codebook::texel_noise(49, 2.f, 1.f));
  ASSERT_EQ(book.word_of.size(), scene.textures.size());
  // 200 textures: at most 12 words, and only those kept that fit 5 or more.
  const std::size_t words = book.words.size() / kTexels;
  EXPECT_GE(words, 3u);
  EXPECT_LE(words, 12u);
  std::vector<int> kind_of_word(words, -1);
  for (std::size_t k = 0; k < scene.textures.size(); ++k) {
    if (scene.kind[k] < 0) {
      EXPECT_EQ(book.word_of[k], -1) << "unique texture " << k;
      continue;
    }
    ASSERT_GE(book.word_of[k], 0) << "copy " << k;
    ASSERT_LT(static_cast<std::size_t>(book.word_of[k]), words);
    // Two copies of one prototype may share it between two words (k-means may split a cluster),
    // but no word serves two prototypes, and each is its members' mean: within a step of theirs.
    int& kind = kind_of_word[static_cast<std::size_t>(book.word_of[k])];
    if (kind < 0) kind = scene.kind[k];
    EXPECT_EQ(kind, scene.kind[k]) << "copy " << k;
    const std::vector<std::uint8_t> p = prototype(scene.kind[k]);
    const std::uint8_t* w = book.words.data() + static_cast<std::size_t>(book.word_of[k]) * kTexels;
    for (int q = 0; q < kTexels; ++q) ASSERT_LE(std::abs(int{w[q]} - int{p[static_cast<std::size_t>(q)]}), 1) << k << ", texel " << q;
  }
  EXPECT_EQ(std::count(kind_of_word.begin(), kind_of_word.end(), -1), 0) << "a kept word that no texture is stored as";
}

TEST(TextureCodebook, FewerThanSixteenTexturesGetNoCodebook) {
  const Scene scene = lattice_like(5, 0);  // 15 textures
  std::vector<const std::uint8_t*> pointers;
  for (const auto& t : scene.textures) pointers.push_back(t.data());
  const texture_codebook::Codebook book = texture_codebook::build_codebook(pointers, kTexels, texture_codebook::texel_noise(49, 2.f, 1.f));
  EXPECT_TRUE(book.words.empty());
  EXPECT_EQ(std::count(book.word_of.begin(), book.word_of.end(), -1), 15);
}

// The scene's textures as a set: gamma 1 and ao_max 1, so value q / 255 quantises back to q; then
// 8 constant particles (buried: stored as one value at any storage). Light, when asked, a ramp.
TextureSet build(const Scene& scene, TextureStorage storage, bool light = false) {
  std::vector<float> ao, light_rows;
  for (const auto& t : scene.textures)
    for (const std::uint8_t v : t) ao.push_back(static_cast<float>(v) / 255.f);
  ao.resize(ao.size() + 8 * kTexels, 0.f);
  for (std::size_t k = 0; k < ao.size(); ++k) light_rows.push_back(static_cast<float>(k % kTexels) / kTexels);
  TextureSet::Builder builder(kRes, ao.size() / kTexels, 1.f, 1.f, 1, storage);
  builder.set_bake_samples(49);
  if (light) {
    builder.enable_light(1.f);
    builder.add_rows(ao, light_rows);
  } else {
    builder.add_rows(ao);
  }
  return std::move(builder).finish();
}

TEST(TextureSet, CodebookStorageStoresSharedTexturesAsCodewordsAndTheRestCompactly) {
  const Scene scene = lattice_like(64, 8);
  const TextureSet set = build(scene, TextureStorage::kCodebook), compact = build(scene, TextureStorage::kCompact);
  const std::size_t copies = 3 * 64, unique = 8;
  ASSERT_EQ(set.size(), copies + unique + 8);
  EXPECT_EQ(set.level_counts().codeword, copies);
  EXPECT_EQ(set.level_counts().compact, unique);
  EXPECT_EQ(set.level_counts().one, 8u);
  EXPECT_GE(set.codebook().size(), 3u * kTexels);
  EXPECT_LE(set.codebook().size(), 12u * kTexels);
  for (std::size_t k = 0; k < set.size(); ++k) {
    if (k < copies) {
      ASSERT_TRUE(set.is_codeword(k)) << k;
      EXPECT_EQ(set.resolution_of(k), kRes);
      EXPECT_GE(set.texels(k), set.codebook().data());
      EXPECT_LT(set.texels(k), set.codebook().data() + set.codebook().size());
      // At every texel centre, the lookup is the prototype's up to a step (the members' mean).
      const std::vector<std::uint8_t> p = prototype(scene.kind[k]);
      for (int j = 0; j < kRes; ++j)
        for (int i = 0; i < kRes; ++i) {
          const float value = 255.f * set.lookup(k, (i + 0.5f) / kRes, (j + 0.5f) / kRes);
          ASSERT_LE(std::abs(value - p[static_cast<std::size_t>(j * kRes + i)]), 1.01f) << k << " at " << i << ", " << j;
        }
    } else {
      // Unique and constant particles are stored as the compact storage stores them.
      EXPECT_FALSE(set.is_codeword(k)) << k;
      EXPECT_EQ(set.resolution_of(k), compact.resolution_of(k)) << k;
      for (const float u : {0.03f, 0.5f, 0.97f})
        for (const float v : {0.01f, 0.4f, 0.99f}) EXPECT_EQ(set.lookup(k, u, v), compact.lookup(k, u, v)) << k;
    }
  }
  // 192 compact textures of 64 bytes fewer, at most 12 codewords of 256 more (the tables are alike).
  EXPECT_LE(set.memory_bytes() + 192 * 64, compact.memory_bytes() + set.codebook().size());
  EXPECT_GE(set.memory_bytes() + 192 * 64, compact.memory_bytes() + set.codebook().size() - 4096);
}

TEST(TextureSet, CodebookStorageKeepsTheLightPlaneAndIsTheSameOnOneThreadAsOnMany) {
  const Scene scene = lattice_like(48, 4);
  const TextureSet many = build(scene, TextureStorage::kCodebook, true);
  TextureSet one;
  tbb::task_arena(1).execute([&] { one = build(scene, TextureStorage::kCodebook, true); });
  ASSERT_TRUE(many.has_light());
  EXPECT_TRUE(std::equal(many.codebook().begin(), many.codebook().end(), one.codebook().begin(), one.codebook().end()));
  EXPECT_TRUE(std::equal(many.resolution_table().begin(), many.resolution_table().end(), one.resolution_table().begin(),
                         one.resolution_table().end()));
  const TextureSet full = build(scene, TextureStorage::kFull, true);
  for (std::size_t k = 0; k < many.size(); ++k) {
    EXPECT_EQ(many.lookup(k, 0.3f, 0.6f), one.lookup(k, 0.3f, 0.6f)) << k;
    EXPECT_EQ(many.lookup_light(k, 0.3f, 0.6f), full.lookup_light(k, 0.3f, 0.6f)) << k;
  }
  EXPECT_GT(many.level_counts().codeword, 0u);
}

// Unique textures (no codeword), each smooth or with a sharp spot, each with noise of up to 3
// steps: the smooth ones at the reduced level, the spotted ones compact.
TEST(TextureSet, CodebookStorageKeepsSmoothUniqueTexturesAt4x4AndSharpOnesCompact) {
  Scene scene;
  Rng rng(9);
  for (int k = 0; k < 40; ++k) {
    std::vector<std::uint8_t> t(kTexels);
    const bool spot = k % 2 == 1;
    for (int j = 0; j < kRes; ++j)
      for (int i = 0; i < kRes; ++i) {
        int value = 80 + 4 * k + 6 * j;  // a gradient of its own (no two alike)
        if (spot && std::abs(i - 5) <= 1 && std::abs(j - 6) <= 1) value = 20;
        value += static_cast<int>(rng.next_u32() % 7) - 3;
        t[static_cast<std::size_t>(j * kRes + i)] = static_cast<std::uint8_t>(std::clamp(value, 0, 255));
      }
    scene.textures.push_back(std::move(t));
    scene.kind.push_back(-1);
  }
  const TextureSet set = build(scene, TextureStorage::kCodebook);
  for (std::size_t k = 0; k < 40; ++k) {
    ASSERT_FALSE(set.is_codeword(k)) << k;
    EXPECT_EQ(set.resolution_of(k), k % 2 == 1 ? set.compact_resolution() : set.reduced_resolution()) << k;
  }
  // The smooth ones' lookups stay within the noise of their texels (a few steps), away from the
  // first and last rows, where a clamped 4x4 lookup cannot follow a ramp's ends.
  for (int j = 2; j < kRes - 2; ++j)
    for (int i = 0; i < kRes; ++i)
      EXPECT_NEAR(255.f * set.lookup(0, (i + 0.5f) / kRes, (j + 0.5f) / kRes), scene.textures[0][static_cast<std::size_t>(j * kRes + i)], 7.f);
}

TEST(TextureSet, CodebookIsAStorageName) {
  EXPECT_EQ(texture_storage_from_name("codebook"), TextureStorage::kCodebook);
  EXPECT_STREQ(to_string(TextureStorage::kCodebook), "codebook");
}

}  // namespace
}  // namespace vicinity
