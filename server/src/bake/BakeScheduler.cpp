#include "bake/BakeScheduler.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include "base/InputError.h"
#include "trace/SphereGrid.h"

namespace vicinity {

struct BakeScheduler::Bakers {
  SphereGrid grid;  // for the inside test and the near neighbours
  tbb::enumerable_thread_specific<ParticleBaker> local;
  Bakers(const SphereBvh& bvh, const BakeSettings& settings)
      : grid(bvh), local([&bvh, &settings, this] { return ParticleBaker(bvh, grid, settings); }) {}
};

BakeScheduler::BakeScheduler(const SphereBvh& bvh, const BakeSettings& settings) : bvh_(bvh), settings_(settings) {
  if (const std::string problem = settings.validate(); !problem.empty()) throw InputError("bake: " + problem);
  bakers_ = std::make_unique<Bakers>(bvh, settings);
}

BakeScheduler::~BakeScheduler() = default;

std::size_t BakeScheduler::grid_bytes() const { return bakers_->grid.memory_bytes(); }

bool BakeScheduler::run(std::size_t count, const ParticleJob& job, BakeProgress& progress, const std::atomic<bool>* stop,
                        const std::atomic<bool>* stop_between_particles) {
  const StopSignal signal{{&progress.cancel, stop}};
  const StopSignal between{{&progress.cancel, stop, stop_between_particles}};
  std::atomic<bool> interrupted{false};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, kTaskParticles), [&](const tbb::blocked_range<std::size_t>& range) {
    ParticleBaker& baker = bakers_->local.local();
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      if (between.raised()) return;
      baker.set_stop(&signal);
      const TexelCounters before = baker.counters();
      job(baker, k);
      const TexelCounters& after = baker.counters();
      progress.rays.fetch_add(after.rays - before.rays, std::memory_order_relaxed);
      progress.culled_rays.fetch_add(after.culled - before.culled, std::memory_order_relaxed);
      progress.light_rays.fetch_add(after.light_rays - before.light_rays, std::memory_order_relaxed);
      progress.light_culled_rays.fetch_add(after.light_culled - before.light_culled, std::memory_order_relaxed);
      progress.culling_disagreements.fetch_add(after.disagreements - before.disagreements, std::memory_order_relaxed);
      const bool cut = baker.interrupted();
      baker.set_stop(nullptr);  // `signal` ends with this run
      if (cut) {
        interrupted.store(true, std::memory_order_relaxed);
        return;
      }
      progress.particles_done.fetch_add(1, std::memory_order_relaxed);
    }
  }, tbb::simple_partitioner());
  return !interrupted.load(std::memory_order_relaxed) && !between.raised();
}

}  // namespace vicinity
