// SceneTextures: one set of baked vicinity-shading textures as the server holds it: the crop they
// were baked for (they apply to that crop only), where they came from (the scene's own
// --textures, or a finished bake job), and the 8-bit TextureSet, loaded from the OpenEXR file on
// first use. A bake's textures are named by the session on the service thread but loaded by the
// render worker that first needs them, so a 100 MB file never stalls the event loop. Thread-safe.
#pragma once

#include <cstddef>
#include <mutex>
#include <optional>
#include <string>

#include "scene/Crop.h"
#include "scene/Scene.h"
#include "textures/LoadTextures.h"
#include "textures/TextureSet.h"

namespace vicinity {

class SceneTextures {
 public:
  // Already loaded (serve --textures, checked against the scene at start; or a converged live
  // bake's, with the id of the done job it was recorded as, if any).
  SceneTextures(TextureSet set, Crop crop, std::string bake_id = {});
  // The result file of bake job `bake_id` of `scene`, loaded (and checked against the scene's
  // geometry hash, the crop and the particle count) by the first set() call. `scene` must
  // outlive this object (the catalog keeps both). Loaded at the default tolerance and `storage`.
  SceneTextures(std::string path, const Scene& scene, Crop crop, int resolution, std::string bake_id,
                TextureStorage storage = kDefaultTextureStorage);

  // The textures for the `particles` selected by the crop; loads them the first time. Throws
  // InputError naming the file when it cannot be loaded or does not match (the same error again
  // on every later call: a broken file is read once).
  const TextureSet& set(std::size_t particles) const;

  const Crop& crop() const { return crop_; }
  const std::string& crop_key() const { return crop_key_; }
  int resolution() const { return resolution_; }
  const std::string& bake_id() const { return bake_id_; }  // empty: the scene's own

 private:
  Crop crop_;
  std::string crop_key_;
  int resolution_ = 0;
  std::string bake_id_;
  std::string path_;
  const Scene* scene_ = nullptr;
  TextureStorage storage_ = kDefaultTextureStorage;
  mutable std::mutex mutex_;
  mutable std::optional<TextureSet> set_;
  mutable std::string error_;
};

}  // namespace vicinity
