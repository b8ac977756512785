#include "bake/Baker.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "bake/BakeScheduler.h"

namespace vicinity {

namespace {

// Rows handed to the sink at a time: at least 2048, and 256 per worker thread, so each chunk's
// barrier (its rows are written in order) idles few of many threads although particles differ
// widely in cost (a buried particle's rays are culled, a surface particle's traced).
std::size_t chunk_particles() {
  return std::max<std::size_t>(2048, 256 * static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()));
}

}  // namespace

struct ChunkBaker::State {
  BakeScheduler scheduler;
  std::size_t texels;
  std::vector<float> ao, light;
  std::vector<std::uint8_t> inside;

  State(const SphereBvh& b, const BakeSettings& s) : scheduler(b, s), texels(static_cast<std::size_t>(s.resolution) * s.resolution) {}
};

ChunkBaker::ChunkBaker(const SphereBvh& bvh, const BakeSettings& settings) : state_(std::make_unique<State>(bvh, settings)) {}

ChunkBaker::~ChunkBaker() = default;

bool ChunkBaker::bake(std::uint64_t first, std::size_t count, BakeProgress& progress, const BakeSink& sink) {
  State& st = *state_;
  const SphereBvh& bvh = st.scheduler.bvh();
  const bool with_light = st.scheduler.settings().light.has_value();
  const std::size_t texels = st.texels;
  if (first > bvh.size() || count > bvh.size() - first) throw std::out_of_range("ChunkBaker::bake: range past the BVH");
  st.ao.resize(count * texels);
  st.inside.resize(count * texels);
  st.light.resize(with_light ? count * texels : 0);
  const bool finished = st.scheduler.run(count, [&](ParticleBaker& baker, std::size_t k) {
    const ParticleRows rows{std::span<float>(st.ao).subspan(k * texels, texels), std::span<std::uint8_t>(st.inside).subspan(k * texels, texels),
                            with_light ? std::span<float>(st.light).subspan(k * texels, texels) : std::span<float>()};
    std::uint64_t inside_count = 0;
    if (!baker.bake(static_cast<std::uint32_t>(first + k), rows, inside_count))
      progress.hidden_particles.fetch_add(1, std::memory_order_relaxed);
    progress.inside_texels.fetch_add(inside_count, std::memory_order_relaxed);
  }, progress);
  if (!finished) return false;
  sink(first, count, std::span<const float>(st.ao), std::span<const std::uint8_t>(st.inside), std::span<const float>(st.light));
  return true;
}

BakeResult bake(const SphereBvh& bvh, const BakeSettings& settings, BakeProgress& progress, const BakeSink& sink) {
  ChunkBaker baker(bvh, settings);  // validates the settings
  const std::size_t n = bvh.size();
  const std::size_t chunk = chunk_particles();
  BakeResult result;
  const auto rows = [&](std::uint64_t first, std::size_t count, std::span<const float> ao, std::span<const std::uint8_t> inside,
                        std::span<const float> light) {
    for (const float v : ao) result.ao_max = std::max(result.ao_max, v);
    for (const float v : light) result.light_max = std::max(result.light_max, v);
    sink(first, count, ao, inside, light);
  };
  for (std::size_t first = 0; first < n; first += chunk) {
    if (!baker.bake(first, std::min(chunk, n - first), progress, rows)) {
      result.cancelled = true;
      break;
    }
  }
  result.rays = progress.rays.load();
  result.inside_texels = progress.inside_texels.load();
  result.culled_rays = progress.culled_rays.load();
  result.culling_disagreements = progress.culling_disagreements.load();
  result.hidden_particles = progress.hidden_particles.load();
  result.light_rays = progress.light_rays.load();
  result.light_culled_rays = progress.light_culled_rays.load();
  return result;
}

}  // namespace vicinity
