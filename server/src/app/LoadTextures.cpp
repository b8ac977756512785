#include "app/LoadTextures.h"

#include "scene/SceneHash.h"
#include "textures/TextureFile.h"

namespace vicinity {

TextureSet load_textures_for(const std::string& path, const Scene& scene, const Crop& crop, std::size_t particles, int tolerance) {
  const TextureFileInfo info = read_texture_info(path);
  check_texture_match(path, info, geometry_hash(scene), describe(crop), particles);
  TextureSet::Builder builder(info.resolution, particles, info.gamma, info.ao_max, tolerance);
  read_texture_rows(path, 4096, [&](std::uint64_t, std::size_t, std::span<const float> ao, std::span<const std::uint8_t>) {
    builder.add_rows(ao);
  });
  return std::move(builder).finish();
}

}  // namespace vicinity
