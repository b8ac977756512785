// bench_reuse: how much a crop changes the textures of the particles it keeps, by distance from
// the cut, for live AO's reuse across crop changes (docs/LIVE_AO.md). Per scene, one bake of
// everything and one of the crop z <= cut (same seed, so a particle's rays are the same in
// both); per kept particle the distance from the cut plane in radii; both sets quantised as the
// renderer sees them (gamma 2, 8 bits, each by its own maximum). Printed per distance band: the
// particles, the share that changed by more than 1 step and the largest change, for unbounded
// rays (no reuse is exact: this is the error of reusing beyond a distance) and for rays bounded
// to D radii (reuse beyond D + a diameter is exact: the table shows 0 there, as the test proves).
//
// Usage: bench_reuse [--n N] [--samples S]   (default 20000 particles, 16x16, S = 49)
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bake/Baker.h"
#include "scene/Generators.h"

namespace vicinity {
namespace {

std::vector<std::uint8_t> quantised(const SphereBvh& bvh, const BakeSettings& settings, double& seconds) {
  BakeProgress progress;
  std::vector<float> ao;
  const auto t0 = std::chrono::steady_clock::now();
  bake(bvh, settings, progress, [&](std::uint64_t, std::size_t, std::span<const float> rows, std::span<const std::uint8_t>, std::span<const float>) {
    ao.insert(ao.end(), rows.begin(), rows.end());
  });
  seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  float hi = 0;
  for (const float v : ao) hi = std::max(hi, v);
  const float scale = hi > 0 ? 255.f / std::sqrt(hi) : 0.f;
  std::vector<std::uint8_t> q(ao.size());
  for (std::size_t k = 0; k < ao.size(); ++k) q[k] = static_cast<std::uint8_t>(std::min(255.f, std::sqrt(std::max(ao[k], 0.f)) * scale + 0.5f));
  return q;
}

void run(const char* name, GeneratorKind kind, std::uint64_t n, int samples, std::optional<float> max_distance) {
  GeneratorParams p;
  p.count = n;
  const Scene scene = generate(kind, p);
  EmbreeDevice device;
  const Bounds3d b = scene.bounds();
  const double cut = 0.5 * (b.lo.z + b.hi.z);
  Crop crop;
  crop.box = Bounds3d{b.lo - Vec3d(1, 1, 1), {b.hi.x + 1, b.hi.y + 1, cut}};
  BakeSettings settings;
  settings.samples = samples;
  settings.max_distance = max_distance;
  const SphereBvh all(device, scene, select(scene, {}));
  const SphereBvh part(device, scene, select(scene, crop));
  double t_all = 0, t_part = 0;
  const std::vector<std::uint8_t> qa = quantised(all, settings, t_all), qp = quantised(part, settings, t_part);
  const std::size_t texels = static_cast<std::size_t>(settings.resolution) * settings.resolution;
  // Distance bands in radii from the cut plane (particles of `part` lie below it).
  const double bands[] = {0, 4, 8, 16, 32, 64, 1e300};
  constexpr int kBands = 6;
  std::size_t count[kBands] = {}, changed[kBands] = {};
  int worst[kBands] = {};
  std::size_t prim_all = 0;
  for (std::uint32_t k = 0; k < part.size(); ++k) {
    const std::uint32_t particle = part.particle(k);
    while (all.particle(static_cast<std::uint32_t>(prim_all)) != particle) ++prim_all;  // both ascending
    const double distance = (cut - scene.position(particle).z) / scene.radius(particle);
    int band = 0;
    while (band + 1 < kBands && distance >= bands[band + 1]) ++band;
    int most = 0;
    for (std::size_t t = 0; t < texels; ++t)
      most = std::max(most, std::abs(int(qp[k * texels + t]) - int(qa[prim_all * texels + t])));
    ++count[band];
    changed[band] += most > 1;
    worst[band] = std::max(worst[band], most);
  }
  std::printf("| %s | %s | %.1f s / %.1f s |", name, max_distance ? (std::to_string(int(*max_distance)) + " radii").c_str() : "unbounded",
              t_all, t_part);
  for (int band = 0; band < kBands; ++band) {
    if (count[band] == 0) std::printf(" - |");
    else std::printf(" %.1f%% (max %d) |", 100.0 * changed[band] / count[band], worst[band]);
  }
  std::printf("\n");
  std::fflush(stdout);
}

}  // namespace
}  // namespace vicinity

int main(int argc, char** argv) {
  std::uint64_t n = 20000;
  int samples = 49;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--n")) n = std::stoull(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--samples")) samples = std::stoi(argv[i + 1]);
  }
  using namespace vicinity;
  std::printf("particles kept by the cut z <= middle whose 8-bit texels (gamma 2) changed by more than 1 step, and the largest change, "
              "by distance from the cut (radii); %llu particles, 16x16, S=%d\n\n",
              static_cast<unsigned long long>(n), samples);
  std::printf("| scene | rays | bake all / crop | 0-4 | 4-8 | 8-16 | 16-32 | 32-64 | > 64 |\n|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& [name, kind] : {std::pair{"fireball", GeneratorKind::Fireball}, std::pair{"dense lattice (cylinder)", GeneratorKind::Cylinder},
                                   std::pair{"sparse random", GeneratorKind::Random}}) {
    run(name, kind, n, samples, std::nullopt);
    run(name, kind, n, samples, 4.f);
  }
}
