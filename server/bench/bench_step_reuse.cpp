// bench_step_reuse: how much of a live bake a step change can keep (live/Reuse.h step_reuse): for
// each pair of consecutive steps of a series, the share of the later step's particles whose
// texture is provably the earlier step's (same id, same position and radius, nothing that moved
// within its ray bound), for rays bounded to D radii. Every particle kept is a particle the live
// bake of the new step does not bake again, so the share is the share of its work saved. Two
// frames: each step in its own (the bounds' centre: what the server does now, where a moving
// boundary changes every float) and every step in the first step's frame (LoadOptions::origin:
// what a shared series frame would keep). The time of the test itself is printed beside it.
//
// Usage: bench_step_reuse SERIES [--distances 1,2,4,8]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "live/Reuse.h"
#include "scene/Crop.h"
#include "scene/Series.h"

namespace vicinity {
namespace {

std::vector<std::uint32_t> everything(const Scene& scene) {
  std::vector<std::uint32_t> all(scene.size());
  for (std::uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  return all;
}

int run(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_step_reuse SERIES [--distances 1,2,4,8]\n");
    return 2;
  }
  std::vector<float> distances = {1, 2, 4, 8};
  for (int i = 2; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--distances") == 0) {
      distances.clear();
      for (const char* p = argv[i + 1]; *p;) {
        char* end = nullptr;
        distances.push_back(std::strtof(p, &end));
        p = *end == ',' ? end + 1 : end;
      }
    }
  SeriesOptions own;
  own.keep_index = false;
  const SceneSeries series(argv[1], own);
  const Scene first = series.load_step(0).scene;
  SeriesOptions shared = own;
  shared.load.origin = first.origin();
  const SceneSeries in_first_frame(argv[1], shared);
  const std::size_t pairs = series.size() - 1;
  std::printf("%s: %zu steps of %zu particles, %zu step changes\n\n", argv[1], series.size(), first.size(), pairs);
  std::printf("| frame | rays bounded to | kept per step change (mean) | min | max | test time per change |\n|---|---|---|---|---|---|\n");
  for (const bool shared_frame : {false, true}) {
    const SceneSeries& s = shared_frame ? in_first_frame : series;
    std::vector<Scene> steps;
    for (std::size_t k = 0; k < s.size(); ++k) steps.push_back(s.load_step(k).scene);
    for (const float d : distances) {
      BakeSettings settings;
      settings.max_distance = d;
      double sum = 0, lo = 1, hi = 0, seconds = 0;
      for (std::size_t k = 0; k + 1 < steps.size(); ++k) {
        const auto donor = everything(steps[k]), target = everything(steps[k + 1]);
        const auto t0 = std::chrono::steady_clock::now();
        const std::size_t kept = step_reuse(steps[k], donor, steps[k + 1], target, settings).size();
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double share = static_cast<double>(kept) / static_cast<double>(target.size());
        sum += share, lo = std::min(lo, share), hi = std::max(hi, share);
      }
      std::printf("| %s | %g radii | %.1f%% | %.1f%% | %.1f%% | %.1f ms |\n", shared_frame ? "the first step's" : "each step's own",
                  static_cast<double>(d), 100 * sum / static_cast<double>(pairs), 100 * lo, 100 * hi,
                  1000 * seconds / static_cast<double>(pairs));
    }
  }
  return 0;
}

}  // namespace
}  // namespace vicinity

int main(int argc, char** argv) { return vicinity::run(argc, argv); }
