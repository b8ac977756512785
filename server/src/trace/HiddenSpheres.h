// HiddenSpheres: which spheres no ray from outside the union of all spheres can see first. A
// sphere whose whole surface lies inside the other spheres is never the first hit of a ray that
// starts outside every sphere, nor the only blocker of a shadow ray from the union's surface: the
// ray enters another sphere first. Leaving such spheres out of the traced geometry gives the same
// first hits (up to ties on a set of measure zero), at the cost of the spheres that remain. It
// matters where a wrong radius makes every sphere overlap thousands of others (scene/OverlapCheck.h):
// each primary ray then crosses hundreds of overlapping boxes before its hit.
//
// The test is exact and conservative. Sphere i's surface is covered by the caps the other spheres
// cut from it; the caps cover it when each cap's boundary circle is covered by the other caps
// (a point of an uncovered region's boundary would lie on one circle and inside no other cap).
// Caps are shrunk by a small angle first, so tangent and near-tangent configurations count as
// uncovered, and at most kCapsTested caps, spread over the sphere, are tested: a subset that
// covers proves it, and a sphere not proven hidden is kept. Neighbours come from a grid sized by the particle
// density, not the radius, so a sphere overlapping thousands of others looks at a few hundred.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace vicinity {

inline constexpr std::size_t kCapsTested = 24;  // the most caps of a sphere the coverage test uses

// `spheres`: x, y, z, r per sphere (4 floats each, `count` spheres). Returns one flag a sphere,
// 1 where its whole surface is proven to lie strictly inside the union of the others. Coincident
// spheres (the same centre and radius) hide each other only once: the later one is hidden.
// Parallel (TBB) over the spheres.
std::vector<std::uint8_t> find_hidden_spheres(std::span<const float> spheres, std::size_t count);

// The coverage test alone, for one sphere of centre `c` (double, any frame) and radius `r`
// against the given other spheres (x, y, z, r each): true when their caps cover its surface.
// Exposed for tests.
bool surface_covered(const double c[3], double r, std::span<const double> others);

}  // namespace vicinity
