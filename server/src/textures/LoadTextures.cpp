#include "textures/LoadTextures.h"

#include <optional>

#include "base/InputError.h"
#include "scene/SceneHash.h"
#include "textures/TextureCache.h"
#include "textures/TextureFile.h"

namespace vicinity {

namespace {

// The file's rows into the set at `tolerance`, and the set into its cache when `key` is set.
TextureSet decode(const std::string& path, const TextureFileInfo& info, std::size_t particles, int tolerance, TextureStorage storage,
                  const std::optional<TextureCacheKey>& key, TextureLoadReport& report) {
  TextureSet::Builder builder(info.resolution, particles, info.gamma, info.ao_max, tolerance, storage);
  builder.set_bake_samples(info.samples);
  if (info.light) builder.enable_light(info.light->max);
  // Half bit patterns, as a version 2 file stores them: the builder maps them to 8 bits by table,
  // with no copy or conversion between the decoded chunk and the set.
  read_texture_half_chunks(path, 4096, [&](const TextureHalfRows& rows) { builder.add_half_rows(rows.ao, rows.light); });
  TextureSet set = std::move(builder).finish();
  if (key) {
    try {
      write_texture_cache(texture_cache_path(path, tolerance, storage), *key, set);
      report.cache_written = true;
    } catch (const InputError&) {
      // A read-only directory (a shared data set): the next load decodes the file again.
    }
  }
  return set;
}

}  // namespace

TextureSet load_textures_for(const std::string& path, const Scene& scene, const Crop& crop, std::size_t particles, int tolerance,
                             TextureStorage storage, TextureCaching caching, TextureLoadReport* report) {
  TextureLoadReport ignored;
  TextureLoadReport& r = report ? *report : ignored;
  // The header is checked every time (it is small): a cache never lets a file of another scene,
  // crop or particle count through.
  const TextureFileInfo info = read_texture_info(path);
  check_texture_match(path, info, geometry_hash(scene), describe(crop), particles);
  const std::optional<TextureCacheKey> key =
      caching == TextureCaching::kOn ? texture_cache_key(path, tolerance, storage) : std::nullopt;
  if (key) {
    if (std::optional<TextureSet> cached = read_texture_cache(texture_cache_path(path, tolerance, storage), *key);
        cached && cached->size() == particles && cached->resolution() == info.resolution && cached->has_light() == info.light.has_value()) {
      r.from_cache = true;
      return std::move(*cached);
    }
  }
  return decode(path, info, particles, tolerance, storage, key, r);
}

bool write_texture_cache_for(const std::string& path, std::size_t particles, TextureStorage storage) {
  const std::optional<TextureCacheKey> key = texture_cache_key(path, kDefaultTextureTolerance, storage);
  if (!key) return false;
  TextureLoadReport report;
  decode(path, read_texture_info(path), particles, kDefaultTextureTolerance, storage, key, report);
  return report.cache_written;
}

}  // namespace vicinity
