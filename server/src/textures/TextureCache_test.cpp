// TextureCache tests: the cached set is the decoded one texel for texel (levels, light plane);
// a cache of another file, tolerance or version, a truncated or corrupted one is ignored; and
// load_textures_for writes it on the first load, reads it on the next, and decodes again when
// the texture file changes or the cache cannot be written.
#include "textures/TextureCache.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "base/TestFiles.h"
#include "math/Rng.h"
#include "scene/SceneBuilder.h"
#include "scene/SceneHash.h"
#include "textures/LoadTextures.h"
#include "textures/TextureFile.h"

namespace vicinity {
namespace {

namespace fs = std::filesystem;

struct TempDir : testing::TempDir {
  TempDir() : testing::TempDir("vicinity-texcache") {}
};

constexpr int kRes = 16;

// Rows of `particles` textures, texel (i, j) of particle k value(k, i, j, rng), as a file stores it.
template <class Value>
std::vector<float> rows_by(std::size_t particles, std::uint64_t seed, Value value) {
  Rng rng(seed);
  std::vector<float> ao(particles * kRes * kRes);
  for (std::size_t k = 0; k < particles; ++k)
    for (int j = 0; j < kRes; ++j)
      for (int i = 0; i < kRes; ++i)
        ao[(k * kRes + static_cast<std::size_t>(j)) * kRes + static_cast<std::size_t>(i)] = stored_texture_value(value(k, i, j, rng));
  return ao;
}

// Rows where particle k is constant (k % 3 == 0), smooth (k % 3 == 1: a 4 x 4 level fits) or
// noisy (full resolution), so a set at tolerance 4 has all three levels.
std::vector<float> rows_of(std::size_t particles, std::uint64_t seed) {
  return rows_by(particles, seed, [](std::size_t k, int, int j, Rng& rng) {
    return k % 3 == 0 ? 0.5f : k % 3 == 1 ? 0.5f + 0.05f * static_cast<float>(j) / kRes : rng.uniform_float();
  });
}

TextureSet set_of(const std::vector<float>& ao, std::size_t particles, int tolerance, bool light,
                  TextureStorage storage = TextureStorage::kFull) {
  TextureSet::Builder builder(kRes, particles, 2.f, 1.f, tolerance, storage);
  if (light) {
    builder.enable_light(0.9f);
    builder.add_rows(ao, ao);
  } else {
    builder.add_rows(ao);
  }
  return std::move(builder).finish();
}

void expect_same_set(const TextureSet& a, const TextureSet& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.resolution(), b.resolution());
  EXPECT_EQ(a.level_counts().one, b.level_counts().one);
  EXPECT_EQ(a.level_counts().reduced, b.level_counts().reduced);
  EXPECT_EQ(a.level_counts().compact, b.level_counts().compact);
  EXPECT_EQ(a.level_counts().full, b.level_counts().full);
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a.resolution_of(k), b.resolution_of(k)) << k;
    const int n = a.resolution_of(k) * a.resolution_of(k);
    ASSERT_EQ(std::vector<std::uint8_t>(a.texels(k), a.texels(k) + n), std::vector<std::uint8_t>(b.texels(k), b.texels(k) + n)) << k;
    EXPECT_EQ(a.lookup(k, 0.3f, 0.7f), b.lookup(k, 0.3f, 0.7f));
  }
  EXPECT_EQ(a.has_light(), b.has_light());
  EXPECT_EQ(a.light_max(), b.light_max());
  EXPECT_TRUE(std::equal(a.light_texels().begin(), a.light_texels().end(), b.light_texels().begin(), b.light_texels().end()));
}

TEST(TextureCache, TheCachedSetIsTheSetTexelForTexel) {
  TempDir dir;
  const std::size_t n = 700;  // several blocks of 256 particles
  const std::vector<float> ao = rows_of(n, 3);
  for (const TextureStorage storage : {TextureStorage::kFull, TextureStorage::kCompact})
    for (const bool light : {false, true}) {
      const TextureCacheKey key{{123456, 42, 7}, 1, storage};
      const TextureSet set = set_of(ao, n, 4, light, storage);
      ASSERT_GT(set.level_counts().one, 0u);
      ASSERT_GT(set.level_counts().reduced, 0u);
      ASSERT_GT(storage == TextureStorage::kFull ? set.level_counts().full : set.level_counts().compact, 0u);
      const fs::path cache = dir.path() / (std::string(light ? "light" : "ao") + to_string(storage) + ".cache");
      write_texture_cache(cache, key, set);
      const std::optional<TextureSet> back = read_texture_cache(cache, key);
      ASSERT_TRUE(back.has_value());
      expect_same_set(set, *back);
      EXPECT_LT(fs::file_size(cache), set.memory_bytes());  // compressed
    }
  const TextureCacheKey key{{123456, 42, 7}, 1};
  const TextureSet empty = set_of({}, 0, 1, false);
  write_texture_cache(dir.path() / "empty.cache", key, empty);
  ASSERT_TRUE(read_texture_cache(dir.path() / "empty.cache", key).has_value());
  EXPECT_EQ(read_texture_cache(dir.path() / "empty.cache", key)->size(), 0u);
}

TEST(TextureCache, AnotherKeyOrADamagedCacheIsNoCache) {
  TempDir dir;
  const std::size_t n = 300;
  const TextureSet set = set_of(rows_of(n, 5), n, 1, false);
  const TextureCacheKey key{{1000, 2000, 3000}, 1};
  const fs::path cache = dir.path() / "c";
  write_texture_cache(cache, key, set);
  ASSERT_TRUE(read_texture_cache(cache, key).has_value());
  TextureCacheKey bytes_differ = key, mtime_differs = key, inode_differs = key, tolerance_differs = key, storage_differs = key;
  bytes_differ.source.size += 1;
  mtime_differs.source.mtime_ns += 1;
  inode_differs.source.inode += 1;
  tolerance_differs.tolerance = -1;
  storage_differs.storage = TextureStorage::kCompact;
  for (const TextureCacheKey& other : {bytes_differ, mtime_differs, inode_differs, tolerance_differs, storage_differs})
    EXPECT_FALSE(read_texture_cache(cache, other).has_value());
  EXPECT_FALSE(read_texture_cache(dir.path() / "absent", key).has_value());

  const std::string bytes = testing::read_all(cache);
  testing::write_all(dir.path() / "truncated", bytes.substr(0, bytes.size() - 9));
  EXPECT_FALSE(read_texture_cache(dir.path() / "truncated", key).has_value());
  testing::write_all(dir.path() / "header-only", bytes.substr(0, 80));
  EXPECT_FALSE(read_texture_cache(dir.path() / "header-only", key).has_value());
  testing::write_all(dir.path() / "longer", bytes + "x");
  EXPECT_FALSE(read_texture_cache(dir.path() / "longer", key).has_value());
  std::string flipped = bytes;
  flipped[bytes.size() / 2] = static_cast<char>(flipped[bytes.size() / 2] ^ 0x10);  // inside the zstd frame
  testing::write_all(dir.path() / "flipped", flipped);
  EXPECT_FALSE(read_texture_cache(dir.path() / "flipped", key).has_value());
  std::string magic = bytes;
  magic[0] = 'V';
  testing::write_all(dir.path() / "magic", magic);
  EXPECT_FALSE(read_texture_cache(dir.path() / "magic", key).has_value());
  std::string version = bytes;
  version[16] = static_cast<char>(kTextureSetVersion + 1);  // the header's first field
  testing::write_all(dir.path() / "version", version);
  EXPECT_FALSE(read_texture_cache(dir.path() / "version", key).has_value());
  std::string count = bytes;
  count[16 + 40] = static_cast<char>(count[16 + 40] + 1);  // one particle more than the table holds
  testing::write_all(dir.path() / "count", count);
  EXPECT_FALSE(read_texture_cache(dir.path() / "count", key).has_value());
}

Scene tiny_scene(std::size_t n) {
  ColumnLayout layout;
  layout.has_radius = true;
  SceneBuilder builder("tiny", "test", {}, layout);
  for (std::size_t k = 0; k < n; ++k) {
    const double p[3] = {static_cast<double>(k), 0, 0};
    builder.add(p, 0.4, nullptr, RecordRef::line(builder.records_seen() + 1));
  }
  return std::move(builder).finish();
}

void write_texture_file(const fs::path& path, const Scene& scene, const std::vector<float>& ao) {
  TextureFileInfo info;
  info.particles = scene.size();
  info.resolution = kRes;
  info.samples = 16;
  info.gamma = 2.f;
  info.scene_hash = geometry_hash(scene);
  info.crop = describe(Crop{});
  TextureFileWriter writer(path.string(), info);
  writer.append(ao, std::vector<std::uint8_t>(ao.size(), 0));
  writer.commit();
}

TEST(TextureCache, LoadsWriteTheCacheThenReadItAndDecodeAgainWhenTheFileChanges) {
  TempDir dir;
  const std::size_t n = 400;
  const Scene scene = tiny_scene(n);
  const fs::path file = dir.path() / "ao.exr";
  write_texture_file(file, scene, rows_of(n, 8));

  TextureLoadReport first, second, off;
  const TextureSet decoded = load_textures_for(file.string(), scene, Crop{}, n, 1, TextureStorage::kFull, TextureCaching::kOn, &first);
  EXPECT_FALSE(first.from_cache);
  EXPECT_TRUE(first.cache_written);
  EXPECT_TRUE(fs::exists(texture_cache_path(file, 1, TextureStorage::kFull)));
  const TextureSet cached = load_textures_for(file.string(), scene, Crop{}, n, 1, TextureStorage::kFull, TextureCaching::kOn, &second);
  EXPECT_TRUE(second.from_cache);
  expect_same_set(decoded, cached);
  load_textures_for(file.string(), scene, Crop{}, n, 1, TextureStorage::kFull, TextureCaching::kOff, &off);
  EXPECT_FALSE(off.from_cache || off.cache_written);

  // Another tolerance, and the other storage, have caches of their own.
  TextureLoadReport other_tolerance, compact, compact_again;
  load_textures_for(file.string(), scene, Crop{}, n, -1, TextureStorage::kFull, TextureCaching::kOn, &other_tolerance);
  EXPECT_FALSE(other_tolerance.from_cache);
  const TextureSet compact_set = load_textures_for(file.string(), scene, Crop{}, n, 1, TextureStorage::kCompact, TextureCaching::kOn, &compact);
  EXPECT_FALSE(compact.from_cache);
  EXPECT_TRUE(fs::exists(texture_cache_path(file, 1, TextureStorage::kCompact)));
  expect_same_set(compact_set, load_textures_for(file.string(), scene, Crop{}, n, 1, TextureStorage::kCompact, TextureCaching::kOn, &compact_again));
  EXPECT_TRUE(compact_again.from_cache);
  EXPECT_GT(compact_set.level_counts().compact, 0u);

  // The file rewritten (another bake): its rows are decoded, not the stale cache's.
  write_texture_file(file, scene, rows_of(n, 9));
  TextureLoadReport rewritten;
  const TextureSet fresh = load_textures_for(file.string(), scene, Crop{}, n, 1, TextureStorage::kFull, TextureCaching::kOn, &rewritten);
  EXPECT_FALSE(rewritten.from_cache);
  expect_same_set(fresh, load_textures_for(file.string(), scene, Crop{}, n, 1, TextureStorage::kFull, TextureCaching::kOff));
  bool any_differs = false;
  for (std::size_t k = 0; k < n && !any_differs; ++k) any_differs = fresh.lookup(k, 0.5f, 0.5f) != decoded.lookup(k, 0.5f, 0.5f);
  EXPECT_TRUE(any_differs);

  // A cache that cannot be written (its path taken by a directory) leaves a normal load.
  const fs::path blocked = dir.path() / "blocked.exr";
  write_texture_file(blocked, scene, rows_of(n, 10));
  fs::create_directories(texture_cache_path(blocked, 1, TextureStorage::kFull));
  TextureLoadReport unwritable;
  expect_same_set(load_textures_for(blocked.string(), scene, Crop{}, n, 1, TextureStorage::kFull, TextureCaching::kOn, &unwritable),
                  load_textures_for(blocked.string(), scene, Crop{}, n, 1, TextureStorage::kFull, TextureCaching::kOff));
  EXPECT_FALSE(unwritable.cache_written || unwritable.from_cache);

  // A file of another scene is refused as before, cache or not.
  EXPECT_THROW(load_textures_for(file.string(), tiny_scene(n + 1), Crop{}, n + 1, 1), InputError);
}

// Rows most of which share one of two textures up to a little noise (codewords), with constant
// and noisy ones between them.
std::vector<float> shared_rows_of(std::size_t particles, std::uint64_t seed) {
  return rows_by(particles, seed, [](std::size_t k, int i, int j, Rng& rng) {
    const float shared = k % 2 == 0 ? 0.3f + 0.04f * static_cast<float>(j) : (i / 4 + j / 4) % 2 == 0 ? 0.8f : 0.35f;
    return k % 10 == 0 ? 0.5f : k % 10 == 1 ? rng.uniform_float() : shared + 0.01f * (rng.uniform_float() - 0.5f);
  });
}

// A codebook set round-trips through its own cache: the codebook and which particle is which word.
TEST(TextureCache, CodebookSetsAreCachedWithTheirCodebook) {
  TempDir dir;
  const std::size_t n = 400;
  const Scene scene = tiny_scene(n);
  const fs::path file = dir.path() / "ao.exr";
  write_texture_file(file, scene, shared_rows_of(n, 8));
  TextureLoadReport first, second;
  const TextureSet decoded = load_textures_for(file.string(), scene, Crop{}, n, 1, TextureStorage::kCodebook, TextureCaching::kOn, &first);
  EXPECT_TRUE(first.cache_written);
  EXPECT_TRUE(fs::exists(dir.path() / ".ao.exr.t1.cb.vicinity-texset"));
  ASSERT_GT(decoded.level_counts().codeword, 0u);
  ASSERT_GT(decoded.level_counts().compact, 0u);
  const TextureSet cached = load_textures_for(file.string(), scene, Crop{}, n, 1, TextureStorage::kCodebook, TextureCaching::kOn, &second);
  EXPECT_TRUE(second.from_cache);
  expect_same_set(decoded, cached);
  EXPECT_EQ(decoded.level_counts().codeword, cached.level_counts().codeword);
  EXPECT_TRUE(std::equal(decoded.codebook().begin(), decoded.codebook().end(), cached.codebook().begin(), cached.codebook().end()));
  EXPECT_EQ(decoded.memory_bytes(), cached.memory_bytes());
  for (std::size_t k = 0; k < n; ++k) {
    ASSERT_EQ(decoded.is_codeword(k), cached.is_codeword(k)) << k;
    if (decoded.is_codeword(k)) {
      EXPECT_EQ(decoded.codeword_of(k), cached.codeword_of(k)) << k;
    }
  }
  // A table naming a codeword the codebook does not hold is refused, as a cache's would be.
  EXPECT_THROW(TextureSet::from_flat("flat", kRes, {0}, std::make_unique<std::uint8_t[]>(1), 0, 0.f, {}, {}, {}), InputError);
  const std::vector<std::uint16_t> beyond = {1};
  EXPECT_THROW(TextureSet::from_flat("flat", kRes, {0}, std::make_unique<std::uint8_t[]>(1), 0, 0.f, {}, std::vector<std::uint8_t>(kRes * kRes),
                                     beyond),
               InputError);
}

}  // namespace
}  // namespace vicinity
