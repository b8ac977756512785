// Helpers for the render tests: hand-made scenes, one Embree device, rendering on N threads.
#pragma once

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <memory>
#include <vector>

#include "math/Rng.h"
#include "render/Renderer.h"
#include "scene/SceneBuilder.h"

namespace vicinity::testing {

struct Ball {
  double x, y, z, r;
  float value = 0.f;
};

inline Scene scene_of(const std::vector<Ball>& balls, const Vec3d& offset = {}) {
  ColumnLayout layout;
  layout.has_radius = true;
  layout.attribute_names = {"value"};
  SceneBuilder builder("test scene", "test", {}, layout);
  for (const Ball& b : balls) {
    const double p[3] = {b.x + offset.x, b.y + offset.y, b.z + offset.z};
    builder.add(p, b.r, &b.value, RecordRef::line(builder.records_seen() + 1));
  }
  return std::move(builder).finish();
}

// `count` balls at uniform positions in the unit cube, of radii radius + spread x uniform and
// uniform values, drawn in that order from Rng(seed, 0).
inline std::vector<Ball> random_balls(std::uint64_t seed, int count, double radius, double spread) {
  std::vector<Ball> balls;
  Rng rng(seed, 0);
  for (int i = 0; i < count; ++i)
    balls.push_back({rng.uniform_double(), rng.uniform_double(), rng.uniform_double(), radius + spread * rng.uniform_double(), rng.uniform_float()});
  return balls;
}

inline EmbreeDevice& device() {
  static EmbreeDevice d;
  return d;
}

// Builds the BVH and renders inside an arena of `threads` threads.
inline Frame render_on(int threads, const Scene& scene, const CameraParams& camera, const RenderSettings& settings,
                       const Crop& crop = {}, HiddenSurfaces hidden = HiddenSurfaces::kKeep) {
  tbb::task_arena arena(threads);
  Frame frame;
  arena.execute([&] {
    const SphereBvh bvh(device(), scene, select(scene, crop), hidden);
    Renderer renderer;
    frame = renderer.render(bvh, camera, settings);
  });
  return frame;
}

// A pinhole camera from `eye` towards `at`.
inline CameraParams looking(Vec3d eye, Vec3d at, double fov = 30, Vec3d up = {0, 1, 0}) {
  CameraParams p;
  p.eye = eye;
  p.look_at = at;
  p.up = up;
  p.fov_deg = fov;
  return p;
}

inline RenderSettings small_settings(int w, int h) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.keep_linear = true;
  s.keep_particles = true;
  return s;
}

inline bool all_finite(const Frame& f) {
  for (float v : f.linear_rgb)
    if (!std::isfinite(v)) return false;
  for (float d : f.depth)
    if (std::isnan(d) || d < 0.f) return false;
  return true;
}

inline std::size_t hits(const Frame& f) {
  std::size_t n = 0;
  for (std::uint32_t p : f.particles) n += p != kNoParticle;
  return n;
}

}  // namespace vicinity::testing
