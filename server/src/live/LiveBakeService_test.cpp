#include "live/LiveBakeService.h"

#include <gtest/gtest.h>

#include <thread>

#include "base/TestFiles.h"
#include "catalog/StepCache.h"
#include "live/LiveTesting.h"
#include "textures/LoadTextures.h"
#include "textures/TextureCache.h"

namespace vicinity {
namespace {

using namespace std::chrono_literals;

class LiveBakeServiceTest : public ::testing::Test {
 protected:
  LiveBakeServiceTest() : dir_("live-service"), catalog_(device_, {}), jobs_(dir_.path() / "state") {
    auto scene = catalog_.make("fireball.ply", testing::live_fireball(3000), Crop{});
    catalog_.add(scene);
    scene_ = scene;
    config_.settings = testing::small_live_settings();
    config_.notify_interval = 0ms;
  }
  LiveAoConfig config_;
  testing::TempDir dir_;
  EmbreeDevice device_;
  SceneCatalog catalog_;
  JobStore jobs_;
  std::shared_ptr<const CatalogScene> scene_;
  std::atomic<int> notified_{0};
  std::function<void()> count_notifications() {
    return [this] { notified_.fetch_add(1); };
  }
  // A view of `crop` in this test's scene, its camera at `eye` (the scene's frame).
  std::shared_ptr<LiveView> view_of(LiveBakeService& service, const Crop& crop, const Vec3d& eye) {
    return service.attach(scene_, crop, describe(crop), eye);
  }
  // The bytes `vicinity bake` writes for `crop` of this test's scene at the live settings.
  std::string cli_bake(const Crop& crop) {
    const std::string cli = (dir_.path() / "cli.exr").string();
    tbb::task_arena(2).execute([&] {
      const auto bvh = scene_->bvhs.get(crop, describe(crop));
      BakeProgress progress;
      bake_to_file(*bvh, crop, config_.settings, progress, cli);
    });
    return testing::file_bytes(cli);
  }
  // The cut-away viewed until its live bake converged, then the cut-away less a slab on the -x
  // side (narrower()): each crop's status once the service is idle.
  static Crop narrower() {
    Crop c = testing::cut_away();
    c.box->lo.x = -0.2;
    return c;
  }
  std::pair<LiveStatus, LiveStatus> crop_change(LiveBakeService& service) {
    auto view = view_of(service, testing::cut_away(), {0, 0, 5});
    EXPECT_TRUE(service.wait_idle(120s));
    const LiveStatus first = view->status();
    view = view_of(service, narrower(), {0, 0, 5});
    EXPECT_TRUE(service.wait_idle(120s));
    return {first, view->status()};
  }
  Crop box_below(double z) {
    Crop c;
    c.box = Bounds3d{{-1, -1, -1}, {1, 1, z}};
    return c;
  }
};

TEST_F(LiveBakeServiceTest, AConvergedLiveBakeIsADoneJobWithTheCliFile) {
  LiveBakeService service(config_, &jobs_, count_notifications());
  const Crop crop = testing::cut_away();
  const auto view = view_of(service, crop, testing::looking_at_cut().eye);
  ASSERT_TRUE(service.wait_idle(120s));
  const LiveStatus status = view->status();
  ASSERT_EQ(status.state, LiveStatus::State::converged) << status.message;
  EXPECT_GT(notified_.load(), 0);
  EXPECT_EQ(view->bake(), nullptr);  // the live textures are gone: the result replaces them
  const auto result = view->result();
  ASSERT_NE(result, nullptr);
  EXPECT_EQ(result->crop_key(), describe(crop));
  ASSERT_FALSE(status.bake_id.empty());
  EXPECT_EQ(result->bake_id(), status.bake_id);
  EXPECT_FALSE(status.saving);
  EXPECT_EQ(status.message, "");

  // The job store has it as done, under the key a REST submission of these parameters makes.
  const JobStore::Submitted again = jobs_.submit({scene_->id, scene_->hash, crop, config_.settings});
  EXPECT_TRUE(again.existing);
  EXPECT_EQ(again.job.id, status.bake_id);
  EXPECT_EQ(again.job.state, JobState::done);

  // Its file is the CLI's, byte for byte.
  EXPECT_EQ(testing::file_bytes(again.job.result_path), cli_bake(crop));
  // Its render-ready cache is beside it, as a bake job's: a load reads it, and it holds the
  // textures the sessions switched to, as decoding the file gives them.
  EXPECT_TRUE(std::filesystem::exists(texture_cache_path(again.job.result_path, kDefaultTextureTolerance, kDefaultTextureStorage)));
  const std::size_t particles = scene_->bvhs.get(crop, describe(crop))->size();
  TextureLoadReport report;
  const TextureSet cached = load_textures_for(again.job.result_path, scene_->scene, crop, particles, kDefaultTextureTolerance,
                                              kDefaultTextureStorage, TextureCaching::kOn, &report);
  EXPECT_TRUE(report.from_cache);
  const TextureSet decoded = load_textures_for(again.job.result_path, scene_->scene, crop, particles, kDefaultTextureTolerance,
                                               kDefaultTextureStorage, TextureCaching::kOff);
  const TextureSet& shown = result->set(particles);
  for (std::uint32_t p = 0; p < particles; p += 7)
    for (const auto& [u, v] : {std::pair{0.3f, 0.6f}, std::pair{0.9f, 0.1f}}) {
      EXPECT_EQ(cached.lookup(p, u, v), decoded.lookup(p, u, v)) << p;
      EXPECT_EQ(shown.lookup(p, u, v), decoded.lookup(p, u, v)) << p;
    }
  // No temporaries are left in results/.
  for (const auto& entry : std::filesystem::directory_iterator(jobs_.results_dir()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
}

// The file is persistence, not convergence: when it cannot be written the sessions keep the
// converged textures, the status says why, and the job is failed (a later POST bakes afresh).
TEST_F(LiveBakeServiceTest, AConvergedBakeWhoseFileCannotBeWrittenKeepsItsTexturesAndSaysWhy) {
  // results/ is a plain file: every write into it fails, also for root.
  std::filesystem::remove_all(jobs_.results_dir());
  testing::write_all(jobs_.results_dir().string(), "not a directory");
  LiveBakeService service(config_, &jobs_, count_notifications());
  const Crop crop = testing::cut_away();
  const auto view = view_of(service, crop, testing::looking_at_cut().eye);
  ASSERT_TRUE(service.wait_idle(120s));
  const LiveStatus status = view->status();
  ASSERT_EQ(status.state, LiveStatus::State::converged) << status.message;
  EXPECT_FALSE(status.saving);
  EXPECT_TRUE(status.message.starts_with("not saved: ")) << status.message;
  const auto result = view->result();
  ASSERT_NE(result, nullptr);
  EXPECT_EQ(result->set(status.particles).size(), status.particles);
  const std::optional<Job> job = jobs_.get(status.bake_id);
  ASSERT_TRUE(job);
  EXPECT_EQ(job->state, JobState::failed);
  EXPECT_NE(job->error.find("could not be saved"), std::string::npos) << job->error;
}

// A crop whose bake is already done (a converged live bake since dropped for memory, or a
// finished REST job, also from before a restart) loads that job's file instead of baking again.
TEST_F(LiveBakeServiceTest, ACropWithADoneBakeLoadsItInsteadOfBaking) {
  const Crop crop = testing::cut_away();
  std::string bake_id;
  {
    LiveBakeService first(config_, &jobs_, count_notifications());
    const auto view = view_of(first, crop, testing::looking_at_cut().eye);
    ASSERT_TRUE(first.wait_idle(120s));
    ASSERT_EQ(view->status().state, LiveStatus::State::converged);
    bake_id = view->status().bake_id;
    ASSERT_FALSE(bake_id.empty());
  }
  LiveBakeService second(config_, &jobs_, count_notifications());
  const auto view = view_of(second, crop, testing::looking_at_cut().eye);
  ASSERT_TRUE(second.wait_idle(120s));
  const LiveStatus status = view->status();
  ASSERT_EQ(status.state, LiveStatus::State::converged) << status.message;
  EXPECT_EQ(status.bake_id, bake_id);
  EXPECT_EQ(second.stats().steps, 0u);  // nothing baked
  const auto result = view->result();
  ASSERT_NE(result, nullptr);
  EXPECT_EQ(result->bake_id(), bake_id);
  // The textures are the job file's.
  const std::optional<Job> job = jobs_.get(bake_id);
  ASSERT_TRUE(job.has_value());
  const TextureSet from_file = load_textures_for(job->result_path, scene_->scene, crop, result->set(scene_->bvhs.get(crop, describe(crop))->size()).size());
  const TextureSet& loaded = result->set(from_file.size());
  for (std::uint32_t p = 0; p < from_file.size(); p += 11) EXPECT_EQ(loaded.lookup(p, 0.3f, 0.6f), from_file.lookup(p, 0.3f, 0.6f)) << p;

  // A file that cannot be read is baked again, not an error.
  std::filesystem::resize_file(job->result_path, 100);
  LiveBakeService third(config_, &jobs_, count_notifications());
  const auto again = view_of(third, crop, testing::looking_at_cut().eye);
  ASSERT_TRUE(third.wait_idle(120s));
  EXPECT_EQ(again->status().state, LiveStatus::State::converged) << again->status().message;
  EXPECT_GT(third.stats().steps, 0u);
}

TEST_F(LiveBakeServiceTest, ACropChangeKeepsTheTexturesItCannotHaveChanged) {
  config_.settings.max_distance = 1.5f;  // bounded rays: reuse is exact
  LiveBakeService service(config_, &jobs_, count_notifications());
  const auto [first, status] = crop_change(service);
  EXPECT_EQ(first.reused, 0u);
  ASSERT_EQ(status.state, LiveStatus::State::converged);
  EXPECT_GT(status.reused, status.particles / 3);
  EXPECT_LT(status.reused, status.particles);
  // Fewer particles baked than the crop has: the reused ones were not baked again ...
  EXPECT_EQ(service.stats().full_textures, status.particles - status.reused + first.particles);
  // ... and the file is still the CLI's.
  EXPECT_EQ(testing::file_bytes(jobs_.get(status.bake_id)->result_path), cli_bake(narrower()));
}

TEST_F(LiveBakeServiceTest, WithUnboundedRaysACropChangeShowsStandInsAndStillBakesThem) {
  config_.reuse_beyond = 3.0;
  LiveBakeService service(config_, &jobs_, count_notifications());
  const auto [first, status] = crop_change(service);
  EXPECT_EQ(first.provisional, 0u);
  ASSERT_EQ(status.state, LiveStatus::State::converged);
  EXPECT_EQ(status.reused, 0u) << "nothing is exact with unbounded rays";
  EXPECT_GT(status.provisional, status.particles / 3);
  EXPECT_LT(status.provisional, status.particles);
  // Every particle of the second crop was baked, stand-ins too, and its file is the CLI's.
  EXPECT_EQ(service.stats().full_textures, first.particles + status.particles);
  EXPECT_EQ(testing::file_bytes(jobs_.get(status.bake_id)->result_path), cli_bake(narrower()));
}

TEST_F(LiveBakeServiceTest, AStepChangeKeepsTheTexturesOfWhatDidNotMove) {
  const std::string path = (dir_.path() / "run.lammpstrj").string();
  testing::write_all(path, testing::two_step_dump(testing::live_fireball(3000)));
  SeriesOptions options;
  options.keep_index = false;
  StepCache steps("run", std::make_shared<SceneSeries>(path, options), Crop{}, LoadOptions{}, device_, {});
  config_.settings.max_distance = 1.5f;
  LiveBakeService service(config_, &jobs_, count_notifications());
  const Vec3d eye{0, -3, 0};
  const auto first = service.attach(steps.get(0), Crop{}, describe(Crop{}), eye);
  ASSERT_TRUE(service.wait_idle(120s));
  ASSERT_EQ(first->status().state, LiveStatus::State::converged);
  const auto second = service.attach(steps.get(1), Crop{}, describe(Crop{}), eye);
  ASSERT_TRUE(service.wait_idle(120s));
  const LiveStatus status = second->status();
  ASSERT_EQ(status.state, LiveStatus::State::converged) << status.message;
  EXPECT_GT(status.reused, status.particles / 2) << "the particles far from the moved region keep their textures";
  EXPECT_LT(status.reused, status.particles);
  // The converged step is the file a fresh bake of that step writes.
  const std::string cli = (dir_.path() / "cli-step1.exr").string();
  tbb::task_arena(2).execute([&] {
    const auto step = steps.get(1);
    BakeProgress progress;
    bake_to_file(*step->bvhs.get(Crop{}, describe(Crop{})), Crop{}, config_.settings, progress, cli);
  });
  EXPECT_EQ(testing::file_bytes(jobs_.get(status.bake_id)->result_path), testing::file_bytes(cli));
}

TEST_F(LiveBakeServiceTest, ACropFloodBakesOnlyTheNewestCrop) {
  config_.settings.samples = 49;  // a crop takes seconds, the flood 1 s
  config_.settings.resolution = 16;
  LiveBakeService service(config_, &jobs_, count_notifications());
  std::shared_ptr<LiveView> view;
  for (int k = 0; k < 50; ++k) {  // 50 crops a second
    const Crop crop = box_below(-0.3 + 0.01 * k);
    view = view_of(service, crop, {0, 0, 5});  // the old view goes as the new one comes
    std::this_thread::sleep_for(20ms);
  }
  const std::uint64_t last = view->status().particles;
  ASSERT_TRUE(service.wait_idle(300s));
  const LiveStatus status = view->status();
  EXPECT_EQ(status.state, LiveStatus::State::converged);
  // Only the newest crop converged, and the 49 abandoned ones got hardly any full texture: each
  // was stopped within one task once the next came (without that, the first crop would have
  // been baked to the end before the second was looked at).
  for (const Job& job : jobs_.list(JobState::done)) EXPECT_EQ(job.crop, describe(box_below(-0.3 + 0.01 * 49))) << job.particles_done;
  const LiveBakeService::Stats stats = service.stats();
  EXPECT_GE(stats.full_textures, status.particles);
  EXPECT_LT(stats.full_textures - status.particles, 49u * 48) << "full textures of abandoned crops; the last has " << last;
}

TEST_F(LiveBakeServiceTest, ClosingTheLastViewStopsTheWork) {
  config_.settings.samples = 49;
  config_.settings.resolution = 16;
  LiveBakeService service(config_, &jobs_, count_notifications());
  const Crop crop = Crop{};
  auto view = view_of(service, crop, {0, 0, 5});
  for (int k = 0; k < 400 && view->status().estimated == 0; ++k) std::this_thread::sleep_for(10ms);
  ASSERT_GT(view->status().estimated, 0u);
  view.reset();  // the session closed mid-bake
  ASSERT_TRUE(service.wait_idle(10s));
  const std::uint64_t steps = service.stats().steps;
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(service.stats().steps, steps);
  EXPECT_TRUE(jobs_.list(JobState::done).empty());
  // Looking again resumes it (the bake was kept) and converges.
  view = view_of(service, crop, {0, 0, 5});
  ASSERT_TRUE(service.wait_idle(300s));
  EXPECT_EQ(view->status().state, LiveStatus::State::converged);
}

TEST_F(LiveBakeServiceTest, ACropAboveTheMemoryLimitIsRefusedWithAMessage) {
  config_.memory_limit = 64 * 1024;  // 64 KiB: not even the BVH fits
  LiveBakeService service(config_, &jobs_, count_notifications());
  const auto view = view_of(service, Crop{}, {0, 0, 5});
  ASSERT_TRUE(service.wait_idle(30s));
  const LiveStatus status = view->status();
  EXPECT_EQ(status.state, LiveStatus::State::unavailable);
  EXPECT_NE(status.message.find("limit of 1 MiB"), std::string::npos) << status.message;
  EXPECT_NE(status.message.find("--live-ao-memory"), std::string::npos) << status.message;
  EXPECT_EQ(view->bake(), nullptr);
}

TEST_F(LiveBakeServiceTest, SixteenViewsOfSixteenCropsStayWithinTheMemoryLimit) {
  // Room for about four of the crops below: the viewed ones are never dropped, the others are
  // refused with a message, and what is held never exceeds the limit.
  const Crop probe = box_below(0.0);
  const auto bvh = scene_->bvhs.get(probe, describe(probe));
  config_.memory_limit = 4 * (LiveBake::memory_estimate(bvh->size(), config_.settings, config_.bake) +
                              static_cast<std::size_t>(bvh->stats().bvh_bytes) + bvh->stats().buffer_bytes);
  LiveBakeService service(config_, nullptr, count_notifications());
  std::vector<std::shared_ptr<LiveView>> views;
  for (int k = 0; k < 16; ++k) {
    const Crop crop = box_below(-0.02 + 0.01 * k);
    views.push_back(view_of(service, crop, {0, 0, 5}));
    EXPECT_LE(service.stats().charged_bytes, config_.memory_limit);
  }
  ASSERT_TRUE(service.wait_idle(300s));
  EXPECT_LE(service.stats().charged_bytes, config_.memory_limit);
  int converged = 0, refused = 0;
  for (const auto& view : views) {
    const LiveStatus status = view->status();
    converged += status.state == LiveStatus::State::converged;
    if (status.state == LiveStatus::State::unavailable) {
      ++refused;
      EXPECT_NE(status.message.find("beyond what other views leave"), std::string::npos) << status.message;
    }
  }
  EXPECT_GE(converged, 3);
  EXPECT_GT(refused, 0);
  EXPECT_EQ(converged + refused, 16);
  // Once those views go, the memory is there for a new crop.
  views.clear();
  const Crop last = box_below(0.3);
  const auto view = view_of(service, last, {0, 0, 5});
  ASSERT_TRUE(service.wait_idle(120s));
  EXPECT_EQ(view->status().state, LiveStatus::State::converged) << view->status().message;
}

TEST_F(LiveBakeServiceTest, ACropThatSelectsNothingIsUnavailable) {
  LiveBakeService service(config_, &jobs_, count_notifications());
  Crop crop;
  crop.box = Bounds3d{{5, 5, 5}, {6, 6, 6}};
  const auto view = view_of(service, crop, {0, 0, 5});
  ASSERT_TRUE(service.wait_idle(30s));
  EXPECT_EQ(view->status().state, LiveStatus::State::unavailable);
  EXPECT_NE(view->status().message.find("the crop selects no particles"), std::string::npos) << view->status().message;
}

TEST_F(LiveBakeServiceTest, UnviewedBakesAreDroppedLeastRecentlyUsedFirst) {
  // Room for one crop of ~half the ball and its BVH, not two.
  const auto bvh = scene_->bvhs.get(box_below(0.0), describe(box_below(0.0)));
  const std::size_t one = LiveBake::memory_estimate(bvh->size(), config_.settings, config_.bake) +
                          static_cast<std::size_t>(bvh->stats().bvh_bytes) + bvh->stats().buffer_bytes;
  config_.memory_limit = one + one / 10;  // not enough for a converged set beside a new bake
  LiveBakeService service(config_, nullptr, count_notifications());  // no job store: results stay in memory only
  {
    const auto a = view_of(service, box_below(0.0), {0, 0, 5});
    ASSERT_TRUE(service.wait_idle(120s));
    EXPECT_EQ(a->status().state, LiveStatus::State::converged);
    EXPECT_TRUE(a->status().bake_id.empty());
  }
  const auto b = view_of(service, box_below(0.02), {0, 0, 5});
  ASSERT_TRUE(service.wait_idle(120s));
  EXPECT_EQ(b->status().state, LiveStatus::State::converged) << b->status().message;
  EXPECT_LE(service.stats().charged_bytes, config_.memory_limit);
  EXPECT_EQ(service.stats().evictions, 1u);  // a's converged textures made room for b's bake
}

}  // namespace
}  // namespace vicinity
