// Helpers for the bake tests: hand-made scenes of spheres, one Embree device, a whole bake
// collected in memory on N threads, and the analytic AO of a sphere under one occluder.
#pragma once

#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "bake/Baker.h"
#include "scene/SceneBuilder.h"
#include "textures/UvMapping.h"

namespace vicinity::testing {

inline EmbreeDevice& bake_device() {
  static EmbreeDevice d;
  return d;
}

// Spheres given as {x, y, z, r}.
inline Scene spheres(const std::vector<std::array<double, 4>>& balls) {
  ColumnLayout layout;
  layout.has_radius = true;
  SceneBuilder builder("bake test", "test", {}, layout);
  for (const auto& b : balls) builder.add(b.data(), b[3], nullptr, RecordRef::line(builder.records_seen() + 1));
  return std::move(builder).finish();
}

struct Baked {
  std::vector<float> ao, light;  // light: empty unless settings.light
  std::vector<std::uint8_t> inside;
  BakeResult result;
};

// Bakes every particle of `scene` (no crop) in an arena of `threads` threads.
inline Baked bake_all(const Scene& scene, const BakeSettings& settings, int threads = 2) {
  Baked out;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    const SphereBvh bvh(bake_device(), scene, select(scene, {}));
    BakeProgress progress;
    out.result = bake(bvh, settings, progress,
                      [&](std::uint64_t, std::size_t, std::span<const float> ao, std::span<const std::uint8_t> in, std::span<const float> light) {
                        out.ao.insert(out.ao.end(), ao.begin(), ao.end());
                        out.inside.insert(out.inside.end(), in.begin(), in.end());
                        out.light.insert(out.light.end(), light.begin(), light.end());
                      });
  });
  return out;
}

// Cosine-weighted visibility at a point with normal n, occluded by one sphere of angular radius
// alpha (sin alpha = R / d) whose centre direction makes angle theta with n: 1 - cos(theta)
// sin^2(alpha) when theta + alpha <= pi/2, and 1 when theta >= pi/2 + alpha (shared/REFERENCE.md).
// Returns -1 between those regimes (the occluder straddles the horizon).
inline double analytic_visibility(const Vec3d& point, const Vec3d& normal, const Vec3d& centre, double R) {
  const Vec3d to = centre - point;
  const double d = length(to);
  const double alpha = std::asin(R / d), theta = std::acos(std::clamp(dot(normal, to) / d, -1.0, 1.0));
  if (theta + alpha <= std::numbers::pi / 2) return 1.0 - std::cos(theta) * std::sin(alpha) * std::sin(alpha);
  if (theta >= std::numbers::pi / 2 + alpha) return 1.0;
  return -1.0;
}

// A texel's expected value: V averaged uniformly over its (u, v) square (as its samples are),
// on a 12x12 grid; -1 when any point of the texel is outside the two analytic regimes.
inline double expected_texel(int i, int j, int res, const Vec3d& occluder, double R) {
  double sum = 0;
  const int g = 12;
  for (int b = 0; b < g; ++b)
    for (int a = 0; a < g; ++a) {
      const Vec3d n = direction_of_uv((i + (a + 0.5) / g) / res, (j + (b + 0.5) / g) / res);
      const double v = analytic_visibility(n * 1.001, n, occluder, R);
      if (v < 0) return -1;
      sum += v;
    }
  return sum / (g * g);
}

}  // namespace vicinity::testing
