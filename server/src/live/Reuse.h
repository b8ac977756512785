// exact_reuse: which particles of a new crop keep, bit for bit, the texture they got in a bake of
// another crop of the same scene, so a crop change re-bakes only what it can have changed.
//
// A particle's texels depend on its seed and source id (the same in every crop) and on the
// spheres its rays, its inside test and its neighbour culling can meet. With rays bounded to
// D radii (settings.max_distance) that is the ball of radius (1 + 1e-3 + max(D, reach)) r around
// its centre (the rays' origins lie 1e-3 r off the surface; `reach` is the culling's neighbour
// reach, whose float test could round differently at its edge). A particle present in both crops
// is taken when no particle present in only one of them comes within that ball (its sphere
// included), with a relative margin of 1e-4 against rounding. Unbounded rays can meet any
// sphere: nothing is provably unchanged, and the list is empty (docs/LIVE_AO.md measures how
// much changes with distance instead). live/LiveBake_test.cpp checks the claim against a fresh bake.
// step_reuse applies the same rule across two steps of a series.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "bake/BakeSettings.h"
#include "scene/Scene.h"

namespace vicinity {

struct ReusePair {
  std::uint32_t target, donor;  // the particle's index (BVH primitive) in the new crop and in the old
};

// `donor` and `target`: the scene indices of each crop's particles, per primitive, ascending (as
// CropSelection keeps them).
std::vector<ReusePair> exact_reuse(const Scene& scene, std::span<const std::uint32_t> donor, std::span<const std::uint32_t> target,
                                   const BakeSettings& settings);

// The same across two steps of a series (a step change with the same crop): particles are matched
// by source id (the file's id column), and one is taken when it has the same position and radius
// in both steps and no particle that moved, appeared or went (in either step's place) comes within
// its ball. Positions are compared as the floats the bakes traced, so only steps re-based on the
// same origin (the same bounds) reuse anything; otherwise the list is empty, as for unbounded rays.
std::vector<ReusePair> step_reuse(const Scene& donor_scene, std::span<const std::uint32_t> donor, const Scene& target_scene,
                                  std::span<const std::uint32_t> target, const BakeSettings& settings);

// Approximate reuse for unbounded rays (settings.max_distance unset), an option (serve
// --live-ao-reuse-beyond R): the particles exact_reuse / step_reuse would keep were the rays
// bounded to `beyond` radii: every particle whose surface is farther than `beyond` of its radii
// from the sphere of each particle the change added, removed or moved. Their old textures are
// close to the new ones, not equal (docs/LIVE_AO.md measures how close by distance), so a live
// bake takes them as stand-ins (LiveBake::take_provisional_rows) and still bakes them, last.
std::vector<ReusePair> approximate_reuse(const Scene& scene, std::span<const std::uint32_t> donor, std::span<const std::uint32_t> target,
                                         const BakeSettings& settings, double beyond);
std::vector<ReusePair> approximate_step_reuse(const Scene& donor_scene, std::span<const std::uint32_t> donor, const Scene& target_scene,
                                              std::span<const std::uint32_t> target, const BakeSettings& settings, double beyond);

}  // namespace vicinity
