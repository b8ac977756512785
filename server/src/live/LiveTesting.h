// Helpers for the live-bake tests: a small fireball, a cut-away crop of it, a camera that looks
// at the cut face, a file bake of the same crop to compare with, and two steps of a series.
#pragma once

#include <tbb/task_arena.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "bake/BakeToFile.h"
#include "base/TestFiles.h"
#include "render/Renderer.h"
#include "scene/Generators.h"
#include "scene/SceneHash.h"
#include "scene/SeriesGenerator.h"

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

// Two steps of a dump: step 1 is step 0 with the particles within 0.25 of the centre moved by
// 0.01 along x (the bounds, and so the origin, stay), as in an MD run where one region moves.
inline std::string two_step_dump(const Scene& scene) {
  std::string text;
  append_dump_block(scene, 0, text);
  std::string moved;
  append_dump_block(scene, 100, moved);
  std::string out;
  std::size_t at = 0, line = 0;
  while (at < moved.size()) {
    const std::size_t end = moved.find('\n', at);
    std::string l = moved.substr(at, end - at);
    if (++line > 9) {  // atom lines: id x y z ...
      std::istringstream in(l);
      std::string id;
      double x = 0, y = 0, z = 0;
      in >> id >> x >> y >> z;
      if (x * x + y * y + z * z < 0.25 * 0.25) {
        std::ostringstream shifted;
        shifted.precision(9);
        shifted << id << ' ' << x + 0.01 << ' ' << y << ' ' << z;
        l = shifted.str() + l.substr(l.find(' ', l.find(' ', l.find(' ', l.find(' ') + 1) + 1) + 1));
      }
    }
    out += l + '\n';
    at = end + 1;
  }
  return text + out;
}

inline std::string file_bytes(const std::filesystem::path& path) { return read_all(path.string()); }

}  // namespace vicinity::testing
