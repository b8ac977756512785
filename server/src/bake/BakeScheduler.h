// BakeScheduler: runs particles through per-thread ParticleBakers in parallel, for both the file
// bake (consecutive chunks, bake/Baker.h) and the live bake (particles in the order views need
// them, live/LiveBake.h). It owns what every particle's bake shares (the sphere grid of the
// inside test and the near-neighbour gathering) and one ParticleBaker per thread, built once.
//
// Work goes in tasks of 8 particles (a few ms), not the auto partitioner's hundreds: TBB moves
// a worker from a low-priority bake arena to a render arena only between tasks, so a task's
// length is how long an interactive frame may wait for that thread, and a cancel or a newer
// request stops the work within one task (a cancel within one texel of a long particle:
// bake/StopSignal.h).
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>

#include "bake/BakeProgress.h"
#include "bake/BakeSettings.h"
#include "bake/ParticleBaker.h"
#include "trace/SphereBvh.h"

namespace vicinity {

class BakeScheduler {
 public:
  static constexpr std::size_t kTaskParticles = 8;

  // Throws InputError for invalid settings. `bvh` and `settings` must outlive the scheduler.
  BakeScheduler(const SphereBvh& bvh, const BakeSettings& settings);
  ~BakeScheduler();
  BakeScheduler(const BakeScheduler&) = delete;
  BakeScheduler& operator=(const BakeScheduler&) = delete;

  const SphereBvh& bvh() const { return bvh_; }
  const BakeSettings& settings() const { return settings_; }
  std::size_t grid_bytes() const;

  // What to do with item k of a run, on the thread's baker (bake() or estimate() of some particle).
  using ParticleJob = std::function<void(ParticleBaker& baker, std::size_t k)>;
  // Calls job(baker, k) for every k in [0, count) in parallel on the calling thread's TBB arena,
  // adding each particle's rays to `progress` (and one to particles_done). Stops once
  // progress.cancel or *stop is set, within a particle between its texels (ParticleBaker::set_stop;
  // the job then uses none of its rows, see ParticleBaker::interrupted()), and once
  // *stop_between_particles is set (a newer request: the particles in hand are worth finishing)
  // before the next particle. Returns false when it stopped early.
  bool run(std::size_t count, const ParticleJob& job, BakeProgress& progress, const std::atomic<bool>* stop = nullptr,
           const std::atomic<bool>* stop_between_particles = nullptr);

 private:
  struct Bakers;
  const SphereBvh& bvh_;
  const BakeSettings& settings_;
  std::unique_ptr<Bakers> bakers_;
};

}  // namespace vicinity
