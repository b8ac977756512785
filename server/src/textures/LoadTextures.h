// load_textures_for: loading baked textures for rendering: checks they belong to the scene and crop, then builds the
// 8-bit TextureSet (gamma, quantisation by the set's maximum) streaming the file's rows. `tolerance`
// (8-bit steps) is TextureSet::Builder's: each particle is kept at 1 x 1, 4 x 4 or full resolution,
// and `storage` keeps the full-resolution ones at 8 x 8 (compact) or 16 x 16 (full).
// A file with baked direct light also fills the set's light plane (TextureSet::has_light()).
// With `caching` on (the default), the set is read from the file's cache when that is current
// (textures/TextureCache.h), and written there after decoding the file otherwise (where the
// directory is writable: elsewhere the load is simply not cached).
#pragma once

#include <string>

#include "scene/Crop.h"
#include "scene/Scene.h"
#include "textures/TextureSet.h"

namespace vicinity {

// The default tolerance of `vicinity render --texture-tolerance`: one 8-bit step (see docs/BAKING.md).
inline constexpr int kDefaultTextureTolerance = 1;
// The default storage of `vicinity render --texture-storage` and `serve --texture-storage`: full.
// Compact (a quarter of the memory) is closer to the converged AO than the baked texels on the
// fireball, sparse random spheres and water, but not on a lattice of touching spheres, whose
// contact spots a 2 x 2 box filter blurs (docs/BENCHMARKS.md, "Compression in memory").
inline constexpr TextureStorage kDefaultTextureStorage = TextureStorage::kFull;

enum class TextureCaching { kOff, kOn };

struct TextureLoadReport {
  bool from_cache = false;   // read from the cache, the file's rows not decoded
  bool cache_written = false;
};

TextureSet load_textures_for(const std::string& path, const Scene& scene, const Crop& crop, std::size_t particles,
                             int tolerance = kDefaultTextureTolerance, TextureStorage storage = kDefaultTextureStorage,
                             TextureCaching caching = TextureCaching::kOn, TextureLoadReport* report = nullptr);

// What a bake does once its file is written: decodes it once at the default tolerance and at
// `storage` (the one its loads will use) and keeps the cache beside it, so that its first load for
// rendering (render --textures, a session using the job, a restarted server) reads the cache
// instead of decoding the file. The file is the
// caller's own, just written for `particles` particles (every load checks its header against the
// scene anyway). True when the cache was written (false: a directory without write access; the
// loads then decode, as before). Throws InputError for a file that cannot be read.
bool write_texture_cache_for(const std::string& path, std::size_t particles, TextureStorage storage = kDefaultTextureStorage);

}  // namespace vicinity
