// NearNeighbours: exact culling of bake rays by the particle's near neighbours. Occlusion is
// any-hit, so a ray that meets any sphere is answered without asking which one is first; in
// dense scenes most rays are stopped by a sphere touching the one they leave. Testing those few
// spheres first, for a whole texel's rays at once, answers most rays without the BVH.
//
// The test is trace/SphereIntersect.h's (the discriminant from the perpendicular distance, not
// b^2 - c), in float, branch-free and vectorised over the rays (one neighbour at a time, so it
// vectorises for any neighbour count). Unbounded rays need no square root.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "bake/TexelRays.h"
#include "trace/SphereBvh.h"
#include "trace/SphereGrid.h"

namespace vicinity {

class NearNeighbours {
 public:
  // At most this many neighbours per particle. Dense data has a few dozen within the default
  // reach (a lattice of touching spheres 32; a protein with hydrogens about 130), so the cap
  // changes nothing there; a radius that makes every sphere overlap thousands is bounded by it.
  static constexpr std::size_t kMaxNeighbours = 256;

  // The spheres other than `prim` whose surface comes within `reach` (scene units) of its
  // surface; of more than kMaxNeighbours, those of the largest angular radius seen from its centre.
  void gather(const SphereGrid& grid, const SphereBvh& bvh, std::uint32_t prim, float reach);
  std::size_t size() const { return ids_.size(); }

  // Keeps, for one texel, the neighbours its rays can meet. The texel's normals lie within the
  // cone (axis, cos/sin of its half-angle) and its rays leave points `lift` from the centre into
  // the hemisphere of their normal; a neighbour entirely below the tangent plane of every such
  // point cannot be met (on a lattice, about a third of them for a 16x16 texture).
  void select_for_texel(const Vec3f& axis, float cos_half_angle, float sin_half_angle, float lift);
  // Keeps all of them: for a batch of a few rays (the hidden-particle probe) the selection costs
  // more than it saves. Repeated calls cost nothing until the next gather or selection.
  void select_all();
  std::size_t selected() const { return x_.size(); }

  // blocked[k] != 0 for each ray k in [first, last) of `rays` whose origin is inside a selected
  // neighbour or that meets one within `tfar` (none: unbounded); 0 otherwise.
  void mark_blocked(const TexelRays& rays, int first, int last, std::optional<float> tfar, std::int32_t* blocked) const;

 private:
  std::vector<std::uint32_t> ids_;
  // Gathered, structure of arrays: centres (BVH frame), radii, and from the particle's centre
  // the unit direction and distance, for select_for_texel's vectorised bound.
  std::vector<float> cx_, cy_, cz_, radius_, ux_, uy_, uz_, distance_;
  std::vector<std::int32_t> keep_;
  std::vector<float> x_, y_, z_, r2_;  // selected for the texel
  bool all_selected_ = false;
};

}  // namespace vicinity
