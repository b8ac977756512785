// Loading baked textures for rendering: checks they belong to the scene and crop, then builds the
// 8-bit TextureSet (gamma, quantisation by the set's maximum) streaming the file's rows.
#pragma once

#include <string>

#include "scene/Crop.h"
#include "scene/Scene.h"
#include "textures/TextureSet.h"

namespace vicinity {

TextureSet load_textures_for(const std::string& path, const Scene& scene, const Crop& crop, std::size_t particles);

}  // namespace vicinity
