// MortonOrder: a BVH's primitives along a Z-order curve of their centres, so that primitives
// next to each other in the order are next to each other in space. Work handed out in that order
// (a bake's tasks) traces rays through the same part of the BVH and the sphere grid one after
// another, and finds them in cache.
#pragma once

#include <cstdint>
#include <vector>

#include "trace/SphereBvh.h"

namespace vicinity {

// Interleaves the low 10 bits of x, y and z (x lowest): the cell's position on the Z-order curve.
std::uint32_t morton_code(std::uint32_t x, std::uint32_t y, std::uint32_t z);

// Every primitive of `bvh` once, by the Morton code of its centre on a 1024^3 grid over the
// BVH's bounds (ties, and a flat or point-like extent, in primitive order).
std::vector<std::uint32_t> morton_order(const SphereBvh& bvh);

}  // namespace vicinity
