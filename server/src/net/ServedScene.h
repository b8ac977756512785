// ServedScene: what every session of a server shares and nobody changes after start: the scene,
// its statistics (the Welcome's attribute ranges), the crop BVH cache, and the baked textures
// with the crop they belong to. Textures apply only to that crop (the check `vicinity render`
// makes, app/LoadTextures); for any other crop a session reports AO unavailable.
#pragma once

#include <optional>
#include <string>

#include "net/BvhCache.h"
#include "scene/Crop.h"
#include "scene/Scene.h"
#include "scene/SceneStats.h"
#include "textures/TextureSet.h"

namespace vicinity::net {

struct ServedTextures {
  TextureSet set;
  Crop crop;                // what they were baked for
  std::string crop_key;     // describe(crop)
};

struct ServedScene {
  const Scene& scene;
  SceneStats stats;
  Crop initial_crop;  // sessions start with this crop (serve's --crop-box / --crop-attribute)
  std::optional<ServedTextures> textures;
  BvhCache& bvhs;
};

}  // namespace vicinity::net
