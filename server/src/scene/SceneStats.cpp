#include "scene/SceneStats.h"

#include <cmath>
#include <limits>

namespace vicinity {

ValueStats compute_stats(std::span<const float> values) {
  ValueStats s;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, sum = 0;
  for (float v : values) {
    if (std::isnan(v)) { ++s.nan; continue; }
    if (std::isinf(v)) { ++s.inf; continue; }
    ++s.finite;
    lo = std::min<double>(lo, v);
    hi = std::max<double>(hi, v);
    sum += v;
  }
  if (s.finite > 0) {
    s.min = lo;
    s.max = hi;
    s.mean = sum / static_cast<double>(s.finite);
  }
  return s;
}

SceneStats compute_stats(const Scene& scene) {
  SceneStats stats;
  if (scene.has_per_particle_radius()) {
    stats.radius = compute_stats(scene.radii());
  } else {
    const float r = scene.global_radius();
    stats.radius = compute_stats(std::span<const float>(&r, 1));
    stats.radius.finite = scene.size();
  }
  for (const Attribute& a : scene.attributes()) stats.attributes.emplace_back(a.name, compute_stats(a.values));
  stats.overlaps = estimate_overlaps(scene);
  return stats;
}

}  // namespace vicinity
