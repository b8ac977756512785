#include "live/Reuse.h"

#include <algorithm>
#include <cmath>
#include <array>
#include <unordered_map>

namespace vicinity {

namespace {

struct Ball {
  Vec3d centre;
  double radius;
};

// Of the `candidates` (each with its sphere in `candidate_spheres`), those that no sphere of
// `changed` comes within `reach` radii of (its sphere included), with a relative margin of 1e-4.
std::vector<ReusePair> clear_of(const std::vector<ReusePair>& candidates, const std::vector<Ball>& candidate_spheres,
                                const std::vector<Ball>& changed, double reach) {
  if (changed.empty() || candidates.empty()) return candidates;
  // The changed particles on a hash grid of cells as large as the largest exclusion distance.
  double largest_changed = 0, largest_reach = 0;
  for (const Ball& b : changed) largest_changed = std::max(largest_changed, b.radius);
  for (const Ball& b : candidate_spheres) largest_reach = std::max(largest_reach, reach * b.radius);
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
    std::vector<std::uint32_t> balls;
  };
  std::unordered_multimap<std::uint64_t, Cell> grid;
  const auto find = [&](const std::array<std::int64_t, 3>& at) -> Cell* {
    const auto [lo, hi] = grid.equal_range(key(at[0], at[1], at[2]));
    for (auto it = lo; it != hi; ++it)
      if (it->second.at == at) return &it->second;
    return nullptr;
  };
  for (std::uint32_t j = 0; j < changed.size(); ++j) {
    const auto at = cell_of(changed[j].centre);
    Cell* c = find(at);
    if (!c) c = &grid.emplace(key(at[0], at[1], at[2]), Cell{at, {}})->second;
    c->balls.push_back(j);
  }
  std::vector<ReusePair> kept;
  kept.reserve(candidates.size());
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const Vec3d ci = candidate_spheres[k].centre;
    const double ri = reach * candidate_spheres[k].radius;
    const auto at = cell_of(ci);
    bool clear = true;
    for (int dx = -1; dx <= 1 && clear; ++dx)
      for (int dy = -1; dy <= 1 && clear; ++dy)
        for (int dz = -1; dz <= 1 && clear; ++dz) {
          const Cell* c = find({at[0] + dx, at[1] + dy, at[2] + dz});
          if (!c) continue;
          for (const std::uint32_t j : c->balls) {
            const Vec3d cj = changed[j].centre;
            const double limit = (ri + changed[j].radius) * (1 + 1e-4);
            if (dot(ci - cj, ci - cj) < limit * limit) {
              clear = false;
              break;
            }
          }
        }
    if (clear) kept.push_back(candidates[k]);
  }
  return kept;
}

double reach_of(const BakeSettings& settings) {
  return 1.0 + 1e-3 + std::max<double>(*settings.max_distance, settings.neighbour_reach);
}

// Particle i's sphere in its scene's local frame.
Ball ball(const Scene& scene, std::uint32_t i) { return {Vec3d(scene.local_position(i)), scene.radius(i)}; }

}  // namespace

std::vector<ReusePair> exact_reuse(const Scene& scene, std::span<const std::uint32_t> donor, std::span<const std::uint32_t> target,
                                   const BakeSettings& settings) {
  std::vector<ReusePair> common;
  if (!settings.max_distance) return common;
  // Merge the two ascending lists: particles in both, and those in only one (the change).
  std::vector<Ball> changed;
  std::size_t d = 0, t = 0;
  while (d < donor.size() || t < target.size()) {
    if (t == target.size() || (d < donor.size() && donor[d] < target[t])) {
      changed.push_back(ball(scene, donor[d++]));
    } else if (d == donor.size() || target[t] < donor[d]) {
      changed.push_back(ball(scene, target[t++]));
    } else {
      common.push_back({static_cast<std::uint32_t>(t), static_cast<std::uint32_t>(d)});
      ++d, ++t;
    }
  }
  if (changed.empty() || common.empty()) return common;
  std::vector<Ball> spheres;
  spheres.reserve(common.size());
  for (const ReusePair& p : common) spheres.push_back(ball(scene, target[p.target]));
  return clear_of(common, spheres, changed, reach_of(settings));
}

std::vector<ReusePair> step_reuse(const Scene& donor_scene, std::span<const std::uint32_t> donor, const Scene& target_scene,
                                  std::span<const std::uint32_t> target, const BakeSettings& settings) {
  if (!settings.max_distance) return {};
  // Same frame, same floats: the two steps were re-based on the same origin (their bounds did
  // not change), so an unmoved particle has bit for bit the position the donor baked it at.
  if (!(donor_scene.origin() == target_scene.origin())) return {};
  std::unordered_map<std::uint32_t, std::uint32_t> donor_of;  // source id -> donor primitive
  donor_of.reserve(donor.size());
  for (std::uint32_t p = 0; p < donor.size(); ++p) donor_of.emplace(donor_scene.source_id(donor[p]), p);
  std::vector<ReusePair> common;
  std::vector<Ball> spheres, changed;
  std::vector<std::uint8_t> donor_kept(donor.size(), 0);
  for (std::uint32_t t = 0; t < target.size(); ++t) {
    const std::uint32_t i = target[t];
    const auto it = donor_of.find(target_scene.source_id(i));
    const bool same = it != donor_of.end() && donor_scene.local_position(donor[it->second]) == target_scene.local_position(i) &&
                      donor_scene.radius(donor[it->second]) == target_scene.radius(i);
    if (same) {
      common.push_back({t, it->second});
      spheres.push_back(ball(target_scene, i));
      donor_kept[it->second] = 1;
    } else {
      changed.push_back(ball(target_scene, i));  // moved, resized or new: where it is now
    }
  }
  for (std::uint32_t p = 0; p < donor.size(); ++p)
    if (!donor_kept[p]) changed.push_back(ball(donor_scene, donor[p]));  // where it was (moved or gone)
  return clear_of(common, spheres, changed, reach_of(settings));
}

namespace {
BakeSettings bounded_to(BakeSettings settings, double beyond) {
  settings.max_distance = static_cast<float>(beyond);
  return settings;
}
}  // namespace

std::vector<ReusePair> approximate_reuse(const Scene& scene, std::span<const std::uint32_t> donor, std::span<const std::uint32_t> target,
                                         const BakeSettings& settings, double beyond) {
  if (!(beyond > 0) || !std::isfinite(beyond)) return {};
  return exact_reuse(scene, donor, target, bounded_to(settings, beyond));
}

std::vector<ReusePair> approximate_step_reuse(const Scene& donor_scene, std::span<const std::uint32_t> donor, const Scene& target_scene,
                                              std::span<const std::uint32_t> target, const BakeSettings& settings, double beyond) {
  if (!(beyond > 0) || !std::isfinite(beyond)) return {};
  return step_reuse(donor_scene, donor, target_scene, target, bounded_to(settings, beyond));
}

}  // namespace vicinity
