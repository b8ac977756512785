#include "scene/RadiusEstimate.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "math/Bounds3.h"

namespace vicinity {

namespace {

constexpr std::size_t kMaxSamples = 10000;
// A sample with no neighbour within this many grid cells is an outlier and does not count
// (searching further would cost O(ring^3) cells per sample).
constexpr int kMaxRing = 6;

// Points binned into a uniform grid by counting sort: cell_start[c]..cell_start[c+1] index
// `order`. Temporary memory: 4 bytes per point plus at most 2 bytes per point of cell starts.
class PointGrid {
 public:
  PointGrid(std::span<const float> x, std::span<const float> y, std::span<const float> z) : x_(x), y_(y), z_(z) {
    const std::size_t n = x.size();
    for (std::size_t i = 0; i < n; ++i) bounds_.extend(Vec3f(x[i], y[i], z[i]));
    const Vec3f e = bounds_.extent();
    const double largest = max_component(e);
    if (largest > 0.0) {
      // About two points per cell for volume data; thin axes count as 1e-3 of the largest one.
      const double thin = largest * 1e-3;
      const double volume = std::max<double>(e.x, thin) * std::max<double>(e.y, thin) * std::max<double>(e.z, thin);
      const double cell = std::cbrt(volume * 2.0 / static_cast<double>(n));
      cell_ = static_cast<float>(std::isfinite(cell) ? std::max(cell, largest * 1e-6) : largest);
    }
    // At most n/2 cells (2 bytes of cell starts per point), however the points cluster.
    const double max_cells = std::max(1.0, static_cast<double>(n) / 2);
    for (;;) {
      for (int a = 0; a < 3; ++a)
        dims_[a] = static_cast<int>(std::clamp(std::ceil(static_cast<double>(e[a]) / cell_), 1.0, double(1 << 20)));
      if (static_cast<double>(dims_[0]) * dims_[1] * dims_[2] <= max_cells) break;
      cell_ *= 1.25f;
    }
    std::vector<std::uint32_t> start(static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2] + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++start[cell_index(i) + 1];
    for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
    order_.resize(n);
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order_[fill[cell_index(i)]++] = static_cast<std::uint32_t>(i);
    cell_start_ = std::move(start);
  }

  float cell_size() const { return cell_; }

  // Distance from point i to its nearest other, non-coincident point; negative if none is near.
  double nearest_distance(std::size_t i) const {
    int c[3];
    cell_coords(i, c);
    double best2 = std::numeric_limits<double>::infinity();
    for (int ring = 0; ring <= kMaxRing; ++ring) {
      for (int dz = -ring; dz <= ring; ++dz)
        for (int dy = -ring; dy <= ring; ++dy)
          for (int dx = -ring; dx <= ring; ++dx) {
            if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != ring) continue;
            const int cx = c[0] + dx, cy = c[1] + dy, cz = c[2] + dz;
            if (cx < 0 || cy < 0 || cz < 0 || cx >= dims_[0] || cy >= dims_[1] || cz >= dims_[2]) continue;
            const std::size_t cell = (static_cast<std::size_t>(cz) * dims_[1] + cy) * dims_[0] + cx;
            for (std::uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
              const std::uint32_t j = order_[k];
              const double ddx = double(x_[j]) - x_[i], ddy = double(y_[j]) - y_[i], ddz = double(z_[j]) - z_[i];
              const double d2 = ddx * ddx + ddy * ddy + ddz * ddz;
              if (d2 > 0.0 && d2 < best2) best2 = d2;
            }
          }
      // Points in rings beyond `ring` are at least ring * cell away.
      const double reach = static_cast<double>(ring) * cell_;
      if (best2 <= reach * reach) break;
    }
    return std::isfinite(best2) ? std::sqrt(best2) : -1.0;
  }

 private:
  void cell_coords(std::size_t i, int c[3]) const {
    const float p[3] = {x_[i], y_[i], z_[i]};
    for (int a = 0; a < 3; ++a)
      c[a] = std::clamp(static_cast<int>((p[a] - bounds_.lo[a]) / cell_), 0, dims_[a] - 1);
  }
  std::size_t cell_index(std::size_t i) const {
    int c[3];
    cell_coords(i, c);
    return (static_cast<std::size_t>(c[2]) * dims_[1] + c[1]) * dims_[0] + c[0];
  }

  std::span<const float> x_, y_, z_;
  Bounds3f bounds_;
  float cell_ = 1.f;
  int dims_[3] = {1, 1, 1};
  std::vector<std::uint32_t> cell_start_, order_;
};

}  // namespace

RadiusEstimate estimate_radius(std::span<const float> x, std::span<const float> y, std::span<const float> z) {
  const std::size_t n = x.size();
  if (n < 2) return {1.f, "the default for a single particle (1 in file units)"};
  const PointGrid grid(x, y, z);
  const std::size_t samples = std::min(n, kMaxSamples);
  double sum = 0;
  std::size_t found = 0;
  for (std::size_t s = 0; s < samples; ++s) {
    const std::size_t i = s * n / samples;
    const double d = grid.nearest_distance(i);
    if (d > 0) { sum += d; ++found; }
  }
  if (found == 0) return {0.5f * grid.cell_size(), "half the grid spacing of the particle density (no neighbours found)"};
  return {static_cast<float>(0.5 * sum / static_cast<double>(found)),
          "half the mean nearest-neighbour distance of " + std::to_string(found) + " sampled particles"};
}

}  // namespace vicinity
