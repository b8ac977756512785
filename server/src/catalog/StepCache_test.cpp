#include "catalog/StepCache.h"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <fstream>
#include <thread>

#include "base/InputError.h"
#include "base/TestFiles.h"
#include "scene/Generators.h"
#include "scene/SceneHash.h"
#include "scene/SeriesGenerator.h"

namespace vicinity {
namespace {

namespace fs = std::filesystem;

// Counts the loader's wake-ups, and lets a test wait for the next ones.
struct Wakes {
  std::mutex mutex;
  std::condition_variable changed;
  int count = 0;
  void wake() {
    {
      const std::lock_guard lock(mutex);
      ++count;
    }
    changed.notify_all();
  }
  // Waits until `resident` holds (a loader finished); false after 30 s.
  template <typename Predicate>
  bool wait_for(Predicate resident) {
    std::unique_lock lock(mutex);
    return changed.wait_for(lock, std::chrono::seconds(30), [&] { return resident(); });
  }
};

Scene cylinder() {
  GeneratorParams p;
  p.count = 2000;
  return generate(GeneratorKind::Cylinder, p);
}

class StepCacheTest : public ::testing::Test {
 protected:
  StepCacheTest() : dir_("step-cache"), base_(cylinder()) {
    path_ = (dir_.path() / "run.lammpstrj").string();
    write_series(base_, 6, path_);
  }
  std::unique_ptr<StepCache> cache(StepCacheConfig config = {}) {
    SeriesOptions options;
    options.keep_index = false;
    auto series = std::make_shared<SceneSeries>(path_, options);
    auto cache = std::make_unique<StepCache>("run", std::move(series), Crop{}, LoadOptions{}, device_, config);
    cache->set_on_ready([this] { wakes_.wake(); });
    return cache;
  }

  testing::TempDir dir_;
  Scene base_;
  std::string path_;
  EmbreeDevice device_;
  Wakes wakes_;
};

TEST_F(StepCacheTest, StepIdsRoundTripAndRefuseOtherForms) {
  EXPECT_EQ(StepCache::step_id("run", 12), "run@12");
  const auto parsed = StepCache::parse_step_id("my.run-2@12");
  ASSERT_TRUE(parsed);
  EXPECT_EQ(parsed->first, "my.run-2");
  EXPECT_EQ(parsed->second, 12u);
  for (const char* bad : {"run", "run@", "@3", "run@3x", "run@-1", "run@ 3"}) EXPECT_FALSE(StepCache::parse_step_id(bad)) << bad;
}

TEST_F(StepCacheTest, AStepIsTheSeriesStepAsACatalogSceneAndIsShared) {
  auto steps = cache();
  ASSERT_EQ(steps->size(), 6u);
  const auto s3 = steps->get(3);
  ASSERT_TRUE(s3);
  EXPECT_EQ(s3->id, "run@3");
  ASSERT_TRUE(s3->step);
  EXPECT_EQ(s3->step->series_id, "run");
  EXPECT_EQ(s3->step->index, 3u);
  EXPECT_EQ(s3->step->info.timestep, std::optional<std::int64_t>(3 * kGeneratedTimestepStride));
  // The same particles as the flow's step 3, written and read back.
  const Scene expected = flow_step(base_, 3);
  ASSERT_EQ(s3->scene.size(), expected.size());
  EXPECT_NEAR(s3->scene.position(17).x, expected.position(17).x, 1e-4 * (1 + std::abs(expected.position(17).x)));
  EXPECT_NE(s3->hash, steps->get(2)->hash);
  // Asked again, from a loader or on the caller's thread: the one shared object.
  EXPECT_EQ(steps->get(3).get(), s3.get());
  EXPECT_EQ(steps->try_get(3).get(), s3.get());
  EXPECT_THROW(steps->get(6), InputError);
}

TEST_F(StepCacheTest, TryGetQueuesTheLoadAndWakesWhenItIsDone) {
  auto steps = cache();
  EXPECT_EQ(steps->try_get(4), nullptr);
  ASSERT_TRUE(wakes_.wait_for([&] { return steps->resident(4); }));
  const auto s4 = steps->try_get(4);
  ASSERT_TRUE(s4);
  EXPECT_EQ(s4->id, "run@4");
  const StepCache::Stats stats = steps->stats();
  EXPECT_EQ(stats.loads, 1u);
  EXPECT_EQ(stats.misses, 1u);
  EXPECT_EQ(stats.hits, 1u);
}

TEST_F(StepCacheTest, PrefetchLoadsAheadWithTheCropsBvhAndCountsItsHits) {
  auto steps = cache();
  EXPECT_EQ(steps->prefetch_after(1, 0), (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(steps->prefetch_after(1, 2), (std::vector<std::size_t>{0, 5}));  // backwards, wrapping
  EXPECT_EQ(steps->prefetch_after(5, 4), (std::vector<std::size_t>{0, 1}));  // forwards past the end: a loop
  EXPECT_EQ(steps->prefetch_after(0, 5), (std::vector<std::size_t>{1, 2}));  // a loop went round
  Crop crop;
  crop.box = Bounds3d{{-1e9, -1e9, -1e9}, {1e9, 1e9, 0.0}};
  steps->prefetch({2, 3, 9}, crop);
  ASSERT_TRUE(wakes_.wait_for([&] { return steps->resident(2) && steps->resident(3); }));
  const auto s2 = steps->try_get(2);
  ASSERT_TRUE(s2);
  // The prefetch built the crop's BVH: a session asking for it now shares that one.
  EXPECT_EQ(s2->bvhs.live(), 1u);
  EXPECT_EQ(s2->bvhs.builds(), 1u);
  s2->bvhs.get(crop, describe(crop));
  EXPECT_EQ(s2->bvhs.builds(), 1u);
  const StepCache::Stats stats = steps->stats();
  EXPECT_EQ(stats.loads, 2u);
  EXPECT_EQ(stats.misses, 0u);
  EXPECT_EQ(stats.prefetch_hits, 1u);
}

TEST_F(StepCacheTest, MemoryStaysWithinTheLimitWhileStepsInUseStayShared) {
  auto probe = cache();
  const std::size_t one = probe->get(0)->scene.memory_bytes();
  probe.reset();
  StepCacheConfig config;
  config.memory_limit = 3 * one;  // the BVHs count too: at most two steps fit
  auto steps = cache(config);
  const auto held = steps->get(0);
  for (std::size_t k = 1; k < 6; ++k) steps->get(k);
  const StepCache::Stats stats = steps->stats();
  EXPECT_LE(stats.cached_bytes, config.memory_limit);
  EXPECT_GE(stats.evictions, 3u);
  EXPECT_LE(stats.cached, 2u);
  EXPECT_FALSE(steps->resident(1));
  // Step 0 left the cache but a session still shows it: asked for again, it is the same object.
  EXPECT_TRUE(steps->resident(0));
  EXPECT_EQ(steps->get(0).get(), held.get());
}

TEST_F(StepCacheTest, AStepThatDoesNotLoadIsReportedByFileAndLineAndTheOthersStillLoad) {
  {
    // Step 2's first atom line is broken after the index was taken (the scan reads headers only).
    SeriesOptions options;
    options.keep_index = false;
    auto series = std::make_shared<SceneSeries>(path_, options);
    const StepInfo step2 = series->step(2);
    std::string text = testing::read_all(path_);
    std::size_t at = step2.offset;
    for (int line = 0; line < 9; ++line) at = text.find('\n', at) + 1;  // the 9 header lines of a block
    text[at] = 'x';
    testing::write_all(path_, text);
    StepCache steps("run", series, Crop{}, LoadOptions{}, device_, {});
    steps.set_on_ready([this] { wakes_.wake(); });
    EXPECT_EQ(steps.try_get(2), nullptr);
    ASSERT_TRUE(wakes_.wait_for([&] { return steps.failure(2).has_value(); }));
    EXPECT_NE(steps.failure(2)->find("run.lammpstrj:"), std::string::npos) << *steps.failure(2);
    EXPECT_EQ(steps.try_get(2), nullptr);  // not tried again
    EXPECT_TRUE(steps.get(3));
    EXPECT_EQ(steps.stats().failures, 1u);
  }
}

TEST_F(StepCacheTest, FollowAddsAppendedStepsAndKeepsTheLoadedOnes) {
  auto steps = cache();
  const auto s1 = steps->get(1);
  std::string block;
  append_dump_block(flow_step(base_, 6), 6 * kGeneratedTimestepStride, block);
  std::ofstream(path_, std::ios::app | std::ios::binary) << block;
  const RefreshResult r = steps->refresh();
  EXPECT_EQ(r.added, 1u);
  EXPECT_FALSE(r.reindexed);
  EXPECT_EQ(steps->size(), 7u);
  EXPECT_EQ(steps->get(1).get(), s1.get());
  EXPECT_EQ(steps->get(6)->step->info.timestep, std::optional<std::int64_t>(600));
}

}  // namespace
}  // namespace vicinity
