// Exact duplicates: particles whose centre and radius are bit-equal (after load) to an earlier
// particle's. A concatenated or restarted trajectory repeats particles, and a missing column
// loads as zeros; such a scene would trace the same sphere k times, and every ray that meets it
// would pay for k coincident hits. The loaders call find_duplicates() once in
// SceneBuilder::finish(); select() (scene/Crop.h) then leaves the duplicates out of every crop
// unless the user asked to keep them (--keep-duplicates), so they are traced and baked once.
//
// The rule for what a duplicate keeps: its own id and attributes stay in the Scene (info,
// statistics and attribute ranges see every row), but it is never a BVH primitive, so every
// frame and every texture shows the first particle of its group: shading takes the first's
// attributes and texture, and a crop keeps a duplicate exactly when it keeps the first.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace vicinity {

// The indices (ascending) of the particles that repeat an earlier particle's x, y, z and radius
// bit for bit. `radii` empty: every particle has the same radius, so positions decide. Linear
// time; while it runs, 2 bits per particle and a hash table of the few candidates (.cpp).
std::vector<std::uint32_t> find_duplicates(std::span<const float> x, std::span<const float> y, std::span<const float> z,
                                           std::span<const float> radii);

}  // namespace vicinity
