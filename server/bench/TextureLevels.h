// Adaptive texture resolution at load, for bench_bake: the memory each tolerance of
// TextureSet::Builder saves and the lookup error it adds, as a Markdown table. The error is the
// difference, in 8-bit steps, between a lookup of the adaptive set and of the full-resolution set
// (tolerance -1) at every full-resolution texel centre of every particle.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>

#include "textures/TextureSet.h"

namespace vicinity {

inline TextureSet build_texture_set(std::span<const float> ao, std::size_t particles, int res, float gamma, float ao_max, int tolerance) {
  TextureSet::Builder builder(res, particles, gamma, ao_max, tolerance);
  builder.add_rows(ao);
  return std::move(builder).finish();
}

// `ao`: the bake's rows (res * res linear floats per particle), quantised as `vicinity render` does.
inline void print_texture_levels(std::span<const float> ao, std::size_t particles, int res, float gamma, float ao_max) {
  const TextureSet full = build_texture_set(ao, particles, res, gamma, ao_max, -1);
  std::printf("\n| tolerance (8-bit steps) | memory | of full | particles at 1 value | at %dx%d | at %dx%d | RMS lookup error (of 255) | max (of 255) |\n",
              full.reduced_resolution(), full.reduced_resolution(), res, res);
  std::printf("|---|---|---|---|---|---|---|---|\n");
  std::printf("| full resolution (-1) | %.2f MB | 100%% | 0 | 0 | %zu | 0 | 0 |\n", static_cast<double>(full.memory_bytes()) / 1e6, full.size());
  for (int tolerance : {0, 1, 2, 4, 8}) {
    const TextureSet set = build_texture_set(ao, particles, res, gamma, ao_max, tolerance);
    double sq = 0, worst = 0;
    for (std::size_t k = 0; k < set.size(); ++k)
      for (int j = 0; j < res; ++j)
        for (int i = 0; i < res; ++i) {
          const float u = (static_cast<float>(i) + 0.5f) / static_cast<float>(res), v = (static_cast<float>(j) + 0.5f) / static_cast<float>(res);
          const double d = 255.0 * (static_cast<double>(set.lookup(k, u, v)) - static_cast<double>(full.lookup(k, u, v)));
          sq += d * d;
          worst = std::max(worst, std::abs(d));
        }
    const TextureSet::LevelCounts& n = set.level_counts();
    std::printf("| %d | %.2f MB | %.1f%% | %zu | %zu | %zu | %.3f | %.2f |\n", tolerance, static_cast<double>(set.memory_bytes()) / 1e6,
                100.0 * static_cast<double>(set.memory_bytes()) / static_cast<double>(set.full_resolution_bytes()), n.one, n.reduced,
                n.full, std::sqrt(sq / (static_cast<double>(res) * res * static_cast<double>(set.size()))), worst);
  }
  std::printf("\n");
}

}  // namespace vicinity
