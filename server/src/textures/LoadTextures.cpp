#include "textures/LoadTextures.h"

#include "scene/SceneHash.h"
#include "textures/TextureFile.h"

namespace vicinity {

TextureSet load_textures_for(const std::string& path, const Scene& scene, const Crop& crop, std::size_t particles, int tolerance) {
  const TextureFileInfo info = read_texture_info(path);
  check_texture_match(path, info, geometry_hash(scene), describe(crop), particles);
  TextureSet::Builder builder(info.resolution, particles, info.gamma, info.ao_max, tolerance);
  if (info.light) builder.enable_light(info.light->max);
  // Half bit patterns, as a version 2 file stores them: the builder maps them to 8 bits by table,
  // with no copy or conversion between the decoded chunk and the set.
  read_texture_half_chunks(path, 4096, [&](const TextureHalfRows& rows) { builder.add_half_rows(rows.ao, rows.light); });
  return std::move(builder).finish();
}

}  // namespace vicinity
