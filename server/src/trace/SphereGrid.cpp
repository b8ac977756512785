#include "trace/SphereGrid.h"

#include <algorithm>
#include <cmath>

namespace vicinity {

namespace {

// Cells a sphere's bounding box overlaps along one axis.
inline void span(float lo, float hi, float origin, float inv_cell, int dim, int& a, int& b) {
  a = std::clamp(static_cast<int>((lo - origin) * inv_cell), 0, dim - 1);
  b = std::clamp(static_cast<int>((hi - origin) * inv_cell), 0, dim - 1);
}

}  // namespace

SphereGrid::SphereGrid(const SphereBvh& bvh) : bvh_(bvh), bounds_(bvh.local_bounds()) {
  const std::size_t n = bvh.size();
  if (n == 0) {
    cell_start_.assign(2, 0);
    return;
  }
  const Vec3f e = bounds_.extent();
  const double largest = std::max<double>(max_component(e), 1e-30);
  cell_ = static_cast<float>(std::max(2.0 * bvh.mean_radius(), largest * 1e-6));
  // Grow the cells until there are at most 2 per sphere and at most 8 references per sphere.
  for (int attempt = 0; attempt < 64; ++attempt) {
    for (int a = 0; a < 3; ++a)
      dims_[a] = static_cast<int>(std::clamp(std::ceil(static_cast<double>(e[a]) / cell_), 1.0, double(1 << 20)));
    const double cells = static_cast<double>(dims_[0]) * dims_[1] * dims_[2];
    double references = 0;
    if (cells <= 2.0 * static_cast<double>(n) + 8) {
      const float inv = 1.f / cell_;
      for (std::uint32_t k = 0; k < n && references <= 8.0 * static_cast<double>(n); ++k) {
        const Vec3f c = bvh.centre(k);
        const float r = bvh.radius(k);
        double count = 1;
        for (int a = 0; a < 3; ++a) {
          int lo, hi;
          span(c[a] - r, c[a] + r, bounds_.lo[a], inv, dims_[a], lo, hi);
          count *= hi - lo + 1;
        }
        references += count;
      }
      if (references <= 8.0 * static_cast<double>(n)) break;
    }
    cell_ *= 1.5f;
  }
  // Counting sort of the references into cells.
  const float inv = 1.f / cell_;
  const std::size_t cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
  cell_start_.assign(cells + 1, 0);
  const auto for_each_cell = [&](std::uint32_t k, auto&& f) {
    const Vec3f c = bvh.centre(k);
    const float r = bvh.radius(k);
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) span(c[a] - r, c[a] + r, bounds_.lo[a], inv, dims_[a], lo[a], hi[a]);
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) f((static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x);
  };
  for (std::uint32_t k = 0; k < n; ++k) for_each_cell(k, [&](std::size_t cell) { ++cell_start_[cell + 1]; });
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  items_.resize(cell_start_.back());
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::uint32_t k = 0; k < n; ++k) for_each_cell(k, [&](std::size_t cell) { items_[fill[cell]++] = k; });
}

void SphereGrid::neighbours(std::uint32_t self, float reach, std::vector<std::uint32_t>& out) const {
  out.clear();
  if (cell_start_.size() < 2 || items_.empty()) return;
  const Vec3f c = bvh_.centre(self);
  const float r = bvh_.radius(self);
  const float inv = 1.f / cell_;
  int lo[3], hi[3];
  // Any neighbour within reach overlaps the box c +- (r + reach) (its bounds are in those cells).
  for (int a = 0; a < 3; ++a) span(c[a] - r - reach, c[a] + r + reach, bounds_.lo[a], inv, dims_[a], lo[a], hi[a]);
  for (int z = lo[2]; z <= hi[2]; ++z)
    for (int y = lo[1]; y <= hi[1]; ++y)
      for (int x = lo[0]; x <= hi[0]; ++x) {
        const std::size_t cell = (static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x;
        const int at[3] = {x, y, z};
        for (std::uint32_t i = cell_start_[cell]; i < cell_start_[cell + 1]; ++i) {
          const std::uint32_t k = items_[i];
          if (k == self) continue;
          // A sphere listed in several of the visited cells is taken in the first of them only
          // (the lowest cell of both its span and the query's on each axis), so no sort is
          // needed to drop repeats: where thousands overlap, sorting them per query dominated.
          const Vec3f ck = bvh_.centre(k);
          const float rk = bvh_.radius(k);
          bool first = true;
          for (int a = 0; a < 3; ++a) {
            int klo, khi;
            span(ck[a] - rk, ck[a] + rk, bounds_.lo[a], inv, dims_[a], klo, khi);
            first = first && at[a] == std::max(klo, lo[a]);
          }
          if (!first) continue;
          const Vec3f d = ck - c;
          const float limit = r + rk + reach;
          if (dot(d, d) < limit * limit) out.push_back(k);
        }
      }
}

bool SphereGrid::cell_of(const Vec3f& p, int c[3]) const {
  if (!bounds_.contains(p)) return false;
  for (int a = 0; a < 3; ++a) c[a] = std::clamp(static_cast<int>((p[a] - bounds_.lo[a]) / cell_), 0, dims_[a] - 1);
  return true;
}

bool SphereGrid::inside_another(const Vec3f& point, std::uint32_t self) const {
  int c[3];
  if (!cell_of(point, c)) return false;
  const std::size_t cell = (static_cast<std::size_t>(c[2]) * dims_[1] + c[1]) * dims_[0] + c[0];
  for (std::uint32_t i = cell_start_[cell]; i < cell_start_[cell + 1]; ++i) {
    const std::uint32_t k = items_[i];
    if (k == self) continue;
    const Vec3f d = point - bvh_.centre(k);
    const double limit = static_cast<double>(bvh_.radius(k)) * (1.0 - 1e-6);
    if (static_cast<double>(dot(d, d)) < limit * limit) return true;
  }
  return false;
}

}  // namespace vicinity
