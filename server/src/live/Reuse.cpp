#include "live/Reuse.h"

#include <algorithm>
#include <cmath>
#include <array>
#include <unordered_map>

namespace vicinity {

std::vector<ReusePair> exact_reuse(const Scene& scene, std::span<const std::uint32_t> donor, std::span<const std::uint32_t> target,
                                   const BakeSettings& settings) {
  std::vector<ReusePair> common;
  if (!settings.max_distance) return common;
  const double reach = 1.0 + 1e-3 + std::max<double>(*settings.max_distance, settings.neighbour_reach);
  // Merge the two ascending lists: particles in both, and those in only one (the change).
  std::vector<std::uint32_t> changed;
  std::size_t d = 0, t = 0;
  while (d < donor.size() || t < target.size()) {
    if (t == target.size() || (d < donor.size() && donor[d] < target[t])) {
      changed.push_back(donor[d++]);
    } else if (d == donor.size() || target[t] < donor[d]) {
      changed.push_back(target[t++]);
    } else {
      common.push_back({static_cast<std::uint32_t>(t), static_cast<std::uint32_t>(d)});
      ++d, ++t;
    }
  }
  if (changed.empty() || common.empty()) return common;

  // The changed particles on a hash grid of cells as large as the largest exclusion distance.
  double largest_changed = 0, largest_reach = 0;
  for (const std::uint32_t j : changed) largest_changed = std::max(largest_changed, static_cast<double>(scene.radius(j)));
  for (const ReusePair& p : common) largest_reach = std::max(largest_reach, reach * scene.radius(target[p.target]));
  const double cell = (largest_reach + largest_changed) * (1 + 1e-4);
  if (!(cell > 0) || !std::isfinite(cell)) return {};
  const auto cell_of = [&](const Vec3d& c) {
    return std::array<std::int64_t, 3>{static_cast<std::int64_t>(std::floor(c.x / cell)), static_cast<std::int64_t>(std::floor(c.y / cell)),
                                       static_cast<std::int64_t>(std::floor(c.z / cell))};
  };
  const auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    return (static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull) ^ (static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full) ^
           (static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ull);
  };
  struct Cell {
    std::array<std::int64_t, 3> at;
    std::vector<std::uint32_t> particles;
  };
  std::unordered_multimap<std::uint64_t, Cell> grid;
  const auto find = [&](const std::array<std::int64_t, 3>& at) -> Cell* {
    const auto [lo, hi] = grid.equal_range(key(at[0], at[1], at[2]));
    for (auto it = lo; it != hi; ++it)
      if (it->second.at == at) return &it->second;
    return nullptr;
  };
  for (const std::uint32_t j : changed) {
    const auto at = cell_of(Vec3d(scene.local_position(j)));
    Cell* c = find(at);
    if (!c) c = &grid.emplace(key(at[0], at[1], at[2]), Cell{at, {}})->second;
    c->particles.push_back(j);
  }
  std::vector<ReusePair> kept;
  kept.reserve(common.size());
  for (const ReusePair& p : common) {
    const std::uint32_t i = target[p.target];
    const Vec3d ci(scene.local_position(i));
    const double ri = reach * scene.radius(i);
    const auto at = cell_of(ci);
    bool clear = true;
    for (int dx = -1; dx <= 1 && clear; ++dx)
      for (int dy = -1; dy <= 1 && clear; ++dy)
        for (int dz = -1; dz <= 1 && clear; ++dz) {
          const Cell* c = find({at[0] + dx, at[1] + dy, at[2] + dz});
          if (!c) continue;
          for (const std::uint32_t j : c->particles) {
            const Vec3d cj(scene.local_position(j));
            const double limit = (ri + scene.radius(j)) * (1 + 1e-4);
            if (dot(ci - cj, ci - cj) < limit * limit) {
              clear = false;
              break;
            }
          }
        }
    if (clear) kept.push_back(p);
  }
  return kept;
}

}  // namespace vicinity
