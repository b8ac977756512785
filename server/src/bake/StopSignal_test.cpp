// A cancel stops a bake within a texel, not at the end of the particle in hand: at the largest
// settings one particle is minutes of rays (issue found when a server's shutdown waited for one).
// The interrupted particle's rows are left out and the baker's state is as good as new.
#include "bake/StopSignal.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "bake/BakeScheduler.h"
#include "bake/BakeTesting.h"
#include "bake/ParticleBaker.h"

namespace vicinity {
namespace {

// Two touching spheres, so rays hit something and neighbours exist.
Scene pair() { return testing::spheres({{0, 0, 0, 1}, {1.5, 0, 0, 1}}); }

// Settings of one particle = 16 * 16 texels of 65536 rays: seconds on a core even in a release
// build, so a flag raised 20 ms in always lands within the particle.
BakeSettings huge() {
  BakeSettings s;
  s.resolution = 16;
  s.samples = 65536;
  return s;
}

TEST(StopSignal, RaisesWhenAnyOfItsFlagsIs) {
  std::atomic<bool> a{false}, b{false};
  const StopSignal none{}, two{{&a, nullptr, &b}};
  EXPECT_FALSE(none.raised());
  EXPECT_FALSE(two.raised());
  b = true;
  EXPECT_TRUE(two.raised());
}

TEST(StopSignal, ARaisedFlagInterruptsAParticleBetweenItsTexels) {
  const Scene scene = pair();
  const SphereBvh bvh(testing::bake_device(), scene, select(scene, {}));
  const SphereGrid grid(bvh);
  const BakeSettings settings = huge();
  ParticleBaker baker(bvh, grid, settings);
  const std::size_t texels = 16 * 16;
  std::vector<float> ao(texels);
  std::vector<std::uint8_t> inside(texels);
  std::uint64_t inside_count = 0;

  std::atomic<bool> cancel{false};
  const StopSignal signal{{&cancel}};
  baker.set_stop(&signal);
  std::thread raiser([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    cancel = true;
  });
  baker.bake(0, ParticleRows{ao, inside, {}}, inside_count);
  raiser.join();
  EXPECT_TRUE(baker.interrupted());
  const std::uint64_t whole = texels * static_cast<std::uint64_t>(settings.samples);
  EXPECT_LT(baker.counters().rays, whole) << "the particle ran to its end";

  // The packets' leftover rays of the interrupted particle are dropped: a later particle on this
  // baker (here the live bake's coarse estimate) is what a fresh baker gives it, bit for bit.
  baker.set_stop(nullptr);
  EXPECT_FALSE(baker.interrupted());
  std::vector<float> estimate(16), fresh_estimate(16);
  baker.estimate(1, 4, 16, estimate);
  ParticleBaker fresh(bvh, grid, settings);
  fresh.estimate(1, 4, 16, fresh_estimate);
  EXPECT_EQ(estimate, fresh_estimate);

  // A raised flag before the first texel: no ray at all.
  const std::uint64_t rays_before = baker.counters().rays;
  baker.set_stop(&signal);
  baker.bake(1, ParticleRows{ao, inside, {}}, inside_count);
  EXPECT_TRUE(baker.interrupted());
  EXPECT_EQ(baker.counters().rays, rays_before);
}

TEST(StopSignal, ACancelEndsASchedulersRunWithinAParticleAndCountsItNotDone) {
  const Scene scene = pair();
  const SphereBvh bvh(testing::bake_device(), scene, select(scene, {}));
  const BakeSettings settings = huge();
  BakeScheduler scheduler(bvh, settings);
  BakeProgress progress;
  std::atomic<int> used{0};
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    progress.cancel = true;
  });
  tbb::task_arena arena(1);
  bool finished = true;
  arena.execute([&] {
    finished = scheduler.run(2, [&](ParticleBaker& baker, std::size_t k) {
      std::vector<float> ao(256);
      std::vector<std::uint8_t> inside(256);
      std::uint64_t inside_count = 0;
      baker.bake(static_cast<std::uint32_t>(k), ParticleRows{ao, inside, {}}, inside_count);
      if (!baker.interrupted()) ++used;
    }, progress);
  });
  canceller.join();
  EXPECT_FALSE(finished);
  EXPECT_EQ(used.load(), 0);
  EXPECT_EQ(progress.particles_done.load(), 0u);
}

TEST(StopSignal, ANewerRequestWaitsForTheParticleInHand) {
  // The live bake's reorder flag stops a run only between particles: a particle cut at every
  // camera move would never finish at settings where one takes longer than the moves' interval.
  const Scene scene = pair();
  const SphereBvh bvh(testing::bake_device(), scene, select(scene, {}));
  BakeSettings settings;
  settings.resolution = 4;
  settings.samples = 16;
  BakeScheduler scheduler(bvh, settings);
  BakeProgress progress;
  std::atomic<bool> reorder{false};
  int calls = 0;
  tbb::task_arena arena(1);
  bool finished = true;
  arena.execute([&] {
    finished = scheduler.run(2, [&](ParticleBaker& baker, std::size_t k) {
      ++calls;
      reorder = true;  // raised while the first particle is baking
      std::vector<float> ao(16);
      std::vector<std::uint8_t> inside(16);
      std::uint64_t inside_count = 0;
      baker.bake(static_cast<std::uint32_t>(k), ParticleRows{ao, inside, {}}, inside_count);
      EXPECT_FALSE(baker.interrupted());
    }, progress, nullptr, &reorder);
  });
  EXPECT_FALSE(finished);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(progress.particles_done.load(), 1u);
}

}  // namespace
}  // namespace vicinity
