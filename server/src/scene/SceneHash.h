// geometry_hash: a 64-bit fingerprint of what shapes a scene's occlusion (count, origin,
// positions and radii, bit for bit, and which exact duplicates are traced once), so baked
// textures can refuse to be used with another scene.
// Attributes are not part of it: they do not change the geometry (a crop by attribute is
// recorded with the textures separately). Not cryptographic; collisions are only accidental.
#pragma once

#include <cstdint>
#include <string>

#include "scene/Crop.h"
#include "scene/Scene.h"

namespace vicinity {

std::uint64_t geometry_hash(const Scene& scene);
std::string hash_hex(std::uint64_t hash);  // 16 lowercase hex digits

// A canonical, human-readable description of a crop ("all", "box lo..hi", "attribute v in [a, b]"),
// the same for equal crops, stored with baked textures.
std::string describe(const Crop& crop);

}  // namespace vicinity
