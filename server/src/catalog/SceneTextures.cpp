#include "catalog/SceneTextures.h"

#include "base/InputError.h"
#include "scene/SceneHash.h"
#include "textures/LoadTextures.h"

namespace vicinity {

SceneTextures::SceneTextures(TextureSet set, Crop crop, std::string bake_id)
    : crop_(std::move(crop)), crop_key_(describe(crop_)), resolution_(set.resolution()), bake_id_(std::move(bake_id)),
      set_(std::move(set)) {}

SceneTextures::SceneTextures(std::string path, const Scene& scene, Crop crop, int resolution, std::string bake_id,
                             TextureStorage storage)
    : crop_(std::move(crop)), crop_key_(describe(crop_)), resolution_(resolution), bake_id_(std::move(bake_id)),
      path_(std::move(path)), scene_(&scene), storage_(storage) {}

const TextureSet& SceneTextures::set(std::size_t particles) const {
  const std::lock_guard lock(mutex_);
  if (set_) return *set_;
  if (!error_.empty()) throw InputError(error_);
  try {
    set_.emplace(load_textures_for(path_, *scene_, crop_, particles, kDefaultTextureTolerance, storage_));
  } catch (const InputError& e) {
    error_ = e.what();
    throw;
  }
  return *set_;
}

}  // namespace vicinity
