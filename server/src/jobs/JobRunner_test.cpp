// The runner with real bakes: a job's file equals bake_to_file()'s (the CLI's path) byte for byte,
// a running job cancels within a second, failures end `failed` with their message, and a runner
// that stops puts its running job back in the queue.
#include "jobs/JobRunner.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <thread>

#include "bake/BakeToFile.h"
#include "base/TestFiles.h"
#include "jobs/JobParams.h"
#include "scene/Generators.h"
#include "scene/SceneHash.h"

namespace vicinity {
namespace {

using testing::TempDir;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

// Scenes by name, one BVH per (scene, crop), built on first use (on the runner's arena).
class TestScenes : public SceneRegistry {
 public:
  void add(const std::string& name, Scene scene) { scenes_.emplace(name, std::move(scene)); }
  const Scene& scene(const std::string& name) const { return scenes_.at(name); }
  std::shared_ptr<const SphereBvh> bvh(const std::string& name, const Crop& crop) override {
    std::lock_guard lock(mutex_);
    const auto it = scenes_.find(name);
    if (it == scenes_.end()) throw InputError("unknown scene '" + name + "'");
    auto& slot = bvhs_[name + "|" + describe(crop)];
    if (!slot) slot = std::make_shared<const SphereBvh>(device_, it->second, select(it->second, crop));
    return slot;
  }
  std::uint64_t geometry_hash(const std::string& name) override {
    std::lock_guard lock(mutex_);
    const auto it = scenes_.find(name);
    if (it == scenes_.end()) throw InputError("unknown scene '" + name + "'");
    return vicinity::geometry_hash(it->second);
  }
  EmbreeDevice& device() { return device_; }

 private:
  EmbreeDevice device_;
  std::mutex mutex_;
  std::map<std::string, Scene> scenes_;
  std::map<std::string, std::shared_ptr<const SphereBvh>> bvhs_;
};

Scene fireball(std::uint64_t count) {
  GeneratorParams p;
  p.count = count;
  return generate(GeneratorKind::Fireball, p);
}

JobRequest request_for(const TestScenes& scenes, const std::string& name, const BakeSettings& settings, const Crop& crop = {}) {
  JobRequest r;
  r.scene = name;
  r.scene_hash = geometry_hash(scenes.scene(name));
  r.crop = crop;
  r.settings = settings;
  return r;
}

// Polls the store until `pred` holds for the job or `timeout` passes; returns the last state seen.
template <class Pred>
Job wait_for(JobStore& store, const std::string& id, Pred pred, std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  Job job = *store.get(id);
  while (!pred(job) && Clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    job = *store.get(id);
  }
  return job;
}
bool finished(const Job& j) { return j.state == JobState::done || j.state == JobState::failed || j.state == JobState::cancelled; }

std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(JobRunner, ABakeRunsToDoneAndItsFileEqualsTheCliPathByteForByte) {
  TempDir dir("jobs");
  TestScenes scenes;
  scenes.add("ball", fireball(300));
  BakeSettings settings;
  settings.resolution = 8;
  settings.samples = 16;
  settings.seed = 5;
  settings.light = BakedLight{{0, 1, 1}, 0.8f};
  Crop crop;
  crop.box = Bounds3d{{-1, -1, -1}, {1, 1, 0.2}};

  JobStore store(dir.path() / "state");
  store.recover();
  const Job job = store.submit(request_for(scenes, "ball", settings, crop)).job;
  {
    JobRunner runner(store, registry_bake_function(scenes), {.concurrent_jobs = 1, .threads = 2, .progress_interval = std::chrono::milliseconds(20)});
    runner.wake();
    const Job done = wait_for(store, job.id, finished, std::chrono::seconds(60));
    ASSERT_EQ(done.state, JobState::done) << done.error;
    EXPECT_EQ(done.progress, 1.0);
    EXPECT_GT(done.particles_done, 0u);
    EXPECT_GT(done.rays, 0u);
    EXPECT_TRUE(done.started_ms && done.finished_ms && *done.finished_ms >= *done.started_ms);
  }
  // The CLI's function, same scene, crop and settings, on a different thread count.
  const std::string cli = dir.file("cli.exr");
  {
    tbb::task_arena arena(1);
    arena.execute([&] {
      const Scene& scene = scenes.scene("ball");
      const SphereBvh bvh(scenes.device(), scene, select(scene, crop));
      BakeProgress progress;
      const BakeResult result = bake_to_file(bvh, crop, settings, progress, cli);
      EXPECT_FALSE(result.cancelled);
      EXPECT_EQ(progress.particles_done.load(), bvh.size());
      EXPECT_EQ(store.get(job.id)->particles_done, bvh.size());
    });
  }
  const std::string a = testing::read_all(job.result_path), b = testing::read_all(cli);
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "job file " << a.size() << " bytes, CLI file " << b.size() << " bytes differ";
  const TextureFileInfo info = read_texture_info(job.result_path);
  EXPECT_EQ(info.crop, describe(crop));
  EXPECT_EQ(info.scene_hash, geometry_hash(scenes.scene("ball")));
  EXPECT_EQ(info.seed, 5u);
  // The file, and the render-ready cache of it the runner keeps beside it (textures/TextureCache.h).
  EXPECT_EQ(files_in(dir.path() / "state" / "results"), (std::vector<std::string>{"." + job.id + ".exr.t1.vicinity-texset", job.id + ".exr"}));
  // Resubmitting returns the finished job and its file.
  const auto again = store.submit(request_for(scenes, "ball", settings, crop));
  EXPECT_TRUE(again.existing);
  EXPECT_EQ(again.job.id, job.id);
  EXPECT_EQ(again.job.state, JobState::done);
}

TEST(JobRunner, ARunningBakeIsCancelledWithinOneSecond) {
  TempDir dir("jobs");
  TestScenes scenes;
  scenes.add("fireball", fireball(20000));
  JobStore store(dir.path());
  const Job job = store.submit(request_for(scenes, "fireball", BakeSettings{})).job;  // S = 49, 16x16
  JobRunner runner(store, registry_bake_function(scenes), {.concurrent_jobs = 1, .threads = 1, .progress_interval = std::chrono::milliseconds(100)});
  runner.wake();
  const Job started = wait_for(store, job.id, [](const Job& j) { return j.particles_done > 0 || finished(j); }, std::chrono::seconds(30));
  ASSERT_EQ(started.state, JobState::running);
  ASSERT_GT(started.particles_done, 0u);
  ASSERT_LT(started.particles_done, 20000u);  // far from done: the bake takes many seconds on one thread
  const auto t0 = Clock::now();
  EXPECT_EQ(store.cancel(job.id), JobState::running);
  const Job end = wait_for(store, job.id, finished, std::chrono::seconds(5));
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_EQ(end.state, JobState::cancelled);
  EXPECT_EQ(end.error, "cancelled while running");
  EXPECT_LT(seconds, 1.0);
  std::printf("cancelled %.3f s after the request, at %llu of 19977 particles\n", seconds,
              static_cast<unsigned long long>(end.particles_done));
  EXPECT_LT(end.particles_done, 20000u);
  // Neither the result nor a temporary is left (the writer's spill was unlinked from the start).
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_TRUE(files_in(dir.path() / "results").empty());
}

TEST(JobRunner, StoppingTheRunnerPutsItsRunningJobBackInTheQueue) {
  TempDir dir("jobs");
  TestScenes scenes;
  scenes.add("fireball", fireball(20000));
  JobStore store(dir.path());
  const Job job = store.submit(request_for(scenes, "fireball", BakeSettings{})).job;
  {
    JobRunner runner(store, registry_bake_function(scenes), {.concurrent_jobs = 1, .threads = 1, .progress_interval = std::chrono::milliseconds(50)});
    runner.wake();
    const Job started = wait_for(store, job.id, [](const Job& j) { return j.particles_done > 0 || finished(j); }, std::chrono::seconds(30));
    ASSERT_EQ(started.state, JobState::running);
  }
  const Job after = *store.get(job.id);
  EXPECT_EQ(after.state, JobState::queued);
  EXPECT_EQ(after.particles_done, 0u);
  EXPECT_TRUE(files_in(dir.path() / "results").empty());
}

TEST(JobRunner, FailuresEndFailedWithTheirMessage) {
  TempDir dir("jobs");
  TestScenes scenes;
  scenes.add("ball", fireball(50));
  JobStore store(dir.path(), {.max_queued = 10, .max_running = 2});
  BakeSettings a, b;
  a.samples = 4;
  b.samples = 5;
  const Job throwing = store.submit(request_for(scenes, "ball", a)).job;
  JobRequest unknown = request_for(scenes, "ball", b);
  unknown.scene = "nowhere";
  const Job missing = store.submit(unknown).job;
  // Submitted for other geometry (the file changed before a restart): refused, not baked.
  BakeSettings c;
  c.samples = 6;
  JobRequest changed = request_for(scenes, "ball", c);
  changed.scene_hash ^= 1;
  const Job stale = store.submit(changed).job;
  int calls = 0;
  SceneRegistry& registry = scenes;
  const BakeFunction fallible = [&](const Job& job, BakeProgress& progress, const std::string& path) {
    ++calls;
    if (job.id == throwing.id) throw std::runtime_error("the bake blew up");
    return registry_bake_function(registry)(job, progress, path);
  };
  {
    JobRunner runner(store, fallible, {.concurrent_jobs = 1, .threads = 1});
    runner.wake();
    EXPECT_EQ(wait_for(store, throwing.id, finished, std::chrono::seconds(20)).error, "the bake blew up");
    const Job m = wait_for(store, missing.id, finished, std::chrono::seconds(20));
    EXPECT_EQ(m.state, JobState::failed);
    EXPECT_EQ(m.error, "unknown scene 'nowhere'");
    const Job s = wait_for(store, stale.id, finished, std::chrono::seconds(20));
    EXPECT_EQ(s.state, JobState::failed);
    EXPECT_NE(s.error.find("is not the geometry this bake was submitted for"), std::string::npos) << s.error;
  }
  EXPECT_EQ(store.get(throwing.id)->state, JobState::failed);
  EXPECT_EQ(calls, 3);
  EXPECT_TRUE(files_in(dir.path() / "results").empty());
}

TEST(JobRunner, RunsQueuedJobsInOrderUpToTheConcurrencyLimit) {
  TempDir dir("jobs");
  TestScenes scenes;
  scenes.add("ball", fireball(100));
  JobStore store(dir.path(), {.max_queued = 10, .max_running = 2});
  std::vector<std::string> ids;
  for (int seed = 0; seed < 4; ++seed) {
    BakeSettings s;
    s.resolution = 4;
    s.samples = 4;
    s.seed = static_cast<std::uint64_t>(seed);
    ids.push_back(store.submit(request_for(scenes, "ball", s)).job.id);
  }
  std::atomic<int> active{0}, most{0};
  SceneRegistry& registry = scenes;
  const BakeFunction counting = [&](const Job& job, BakeProgress& progress, const std::string& path) {
    const int now = ++active;
    int seen = most.load();
    while (now > seen && !most.compare_exchange_weak(seen, now)) {}
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const BakeResult r = registry_bake_function(registry)(job, progress, path);
    --active;
    return r;
  };
  {
    JobRunner runner(store, counting, {.concurrent_jobs = 3, .threads = 2});
    runner.wake();
    for (const std::string& id : ids) EXPECT_EQ(wait_for(store, id, finished, std::chrono::seconds(30)).state, JobState::done);
  }
  EXPECT_EQ(most.load(), 2);  // three workers, but the store's max_running is 2
  EXPECT_EQ(files_in(dir.path() / "results").size(), 8u);  // each job's file and its texture cache
}

}  // namespace
}  // namespace vicinity
