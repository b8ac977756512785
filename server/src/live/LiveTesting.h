// Helpers for the live-bake tests: a small fireball, a cut-away crop of it, a camera that looks
// at the cut face, and a file bake of the same crop to compare with.
#pragma once

#include <tbb/task_arena.h>

#include <filesystem>
#include <string>
#include <vector>

#include "bake/BakeToFile.h"
#include "base/TestFiles.h"
#include "render/Renderer.h"
#include "scene/Generators.h"
#include "scene/SceneHash.h"

namespace vicinity::testing {

inline Scene live_fireball(std::uint64_t count) {
  GeneratorParams p;
  p.count = count;
  return generate(GeneratorKind::Fireball, p);
}

// The demo's cut-away: everything below z = 0.1 of the unit ball.
inline Crop cut_away() {
  Crop crop;
  crop.box = Bounds3d{{-1, -1, -1}, {1, 1, 0.1}};
  return crop;
}

// Looking down at the cut face from above and to the side.
inline CameraParams looking_at_cut() {
  CameraParams c;
  c.eye = {1.6, -2.2, 2.4};
  c.look_at = {0, 0, 0};
  c.up = {0, 0, 1};
  return c;
}

// Small, fast settings with every feature a live bake has (the probe included).
inline BakeSettings small_live_settings() {
  BakeSettings s;
  s.resolution = 8;
  s.samples = 9;
  s.hidden_probe = 2;
  s.seed = 7;
  return s;
}

inline std::string file_bytes(const std::filesystem::path& path) { return read_all(path.string()); }

}  // namespace vicinity::testing
