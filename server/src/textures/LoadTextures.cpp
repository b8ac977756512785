#include "textures/LoadTextures.h"

#include "base/InputError.h"
#include "scene/SceneHash.h"
#include "textures/TextureCache.h"
#include "textures/TextureFile.h"

namespace vicinity {

TextureSet load_textures_for(const std::string& path, const Scene& scene, const Crop& crop, std::size_t particles, int tolerance,
                             TextureCaching caching, TextureLoadReport* report) {
  TextureLoadReport ignored;
  TextureLoadReport& r = report ? *report : ignored;
  // The header is checked every time (it is small): a cache never lets a file of another scene,
  // crop or particle count through.
  const TextureFileInfo info = read_texture_info(path);
  check_texture_match(path, info, geometry_hash(scene), describe(crop), particles);
  const std::optional<TextureCacheKey> key =
      caching == TextureCaching::kOn ? texture_cache_key(path, tolerance) : std::nullopt;
  const std::filesystem::path cache = texture_cache_path(path, tolerance);
  if (key) {
    if (std::optional<TextureSet> cached = read_texture_cache(cache, *key);
        cached && cached->size() == particles && cached->resolution() == info.resolution && cached->has_light() == info.light.has_value()) {
      r.from_cache = true;
      return std::move(*cached);
    }
  }
  TextureSet::Builder builder(info.resolution, particles, info.gamma, info.ao_max, tolerance);
  if (info.light) builder.enable_light(info.light->max);
  // Half bit patterns, as a version 2 file stores them: the builder maps them to 8 bits by table,
  // with no copy or conversion between the decoded chunk and the set.
  read_texture_half_chunks(path, 4096, [&](const TextureHalfRows& rows) { builder.add_half_rows(rows.ao, rows.light); });
  TextureSet set = std::move(builder).finish();
  if (key) {
    try {
      write_texture_cache(cache, *key, set);
      r.cache_written = true;
    } catch (const InputError&) {
      // A read-only directory (a shared data set): the next load decodes the file again.
    }
  }
  return set;
}

bool write_texture_cache_for(const std::string& path, const Scene& scene, const Crop& crop, std::size_t particles) {
  TextureLoadReport report;
  load_textures_for(path, scene, crop, particles, kDefaultTextureTolerance, TextureCaching::kOn, &report);
  return report.cache_written || report.from_cache;
}

}  // namespace vicinity
