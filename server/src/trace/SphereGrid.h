// SphereGrid: a uniform grid of references to a SphereBvh's spheres, for exact point-in-sphere
// queries (the bake's inside texels). Embree 3.13's rtcPointQuery does not visit sphere-point
// (curve) primitives, so the grid is ours: each sphere is listed in every cell its bounding box
// overlaps; a query visits the one cell holding the point. The cell size starts at twice the mean
// radius and grows until cells and references stay within a few per sphere, so memory is bounded
// however the radii are spread (a few huge spheres cost cells, never an unbounded grid).
#pragma once

#include <cstdint>
#include <vector>

#include "math/Bounds3.h"
#include "trace/SphereBvh.h"

namespace vicinity {

class SphereGrid {
 public:
  explicit SphereGrid(const SphereBvh& bvh);

  // True when `point` (scene local frame) lies strictly inside a sphere other than primitive
  // `self`: |point - c| < r (1 - 1e-6), so the contact point of two touching spheres is inside
  // neither. Any thread.
  bool inside_another(const Vec3f& point, std::uint32_t self) const;

  // Sets `out` to every sphere other than `self` whose surface comes within `reach` of the
  // surface of the sphere (c, r): |c_k - c| < r + r_k + reach; each once, in no particular order.
  void neighbours(std::uint32_t self, float reach, std::vector<std::uint32_t>& out) const;

  std::size_t memory_bytes() const { return (cell_start_.size() + items_.size()) * sizeof(std::uint32_t); }

 private:
  bool cell_of(const Vec3f& p, int c[3]) const;

  const SphereBvh& bvh_;
  Bounds3f bounds_;
  float cell_ = 1.f;
  int dims_[3] = {1, 1, 1};
  std::vector<std::uint32_t> cell_start_, items_;
};

}  // namespace vicinity
