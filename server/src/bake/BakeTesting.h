// Helpers for the bake tests: hand-made scenes of spheres, one Embree device, and a whole bake
// collected in memory on N threads.
#pragma once

#include <tbb/task_arena.h>

#include <array>
#include <vector>

#include "bake/Baker.h"
#include "scene/SceneBuilder.h"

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

}  // namespace vicinity::testing
