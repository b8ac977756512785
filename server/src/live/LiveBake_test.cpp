#include "live/LiveBake.h"

#include <gtest/gtest.h>

#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>

#include "base/TestFiles.h"
#include "bake/BakeTesting.h"
#include "live/LiveTesting.h"
#include "scene/Series.h"
#include "textures/LoadTextures.h"

namespace vicinity {
namespace {

using testing::bake_device;

struct Fixture {
  Scene scene = testing::live_fireball(3000);
  Crop crop = testing::cut_away();
  std::shared_ptr<const SphereBvh> bvh = std::make_shared<SphereBvh>(bake_device(), scene, select(scene, crop));
  BakeSettings settings = testing::small_live_settings();
};

void run_to_convergence(LiveBake& live) {
  for (int guard = 0; live.step(nullptr); ++guard) ASSERT_LT(guard, 100000);
}

// A frame of the crop (with the live bake's textures when given) and the hint it gives.
Frame render_view(const SphereBvh& bvh, const CameraParams& camera, int width, int height, int supersample, const LiveBake* live,
                  ViewHint& hint) {
  Renderer renderer;
  RenderSettings rs;
  rs.width = width;
  rs.height = height;
  rs.supersample = supersample;
  rs.keep_primitives = true;
  if (live) rs.shading.live_textures = &live->textures();
  Frame frame = renderer.render(bvh, camera, rs);
  ViewCoverage coverage;
  coverage.measure(frame, bvh.size(), live ? &live->textures() : nullptr);
  hint = coverage.hint(frame, camera.eye - bvh.scene().origin());
  return frame;
}

// The particles a frame of the crop hits, with their pixel counts.
ViewHint frame_hint(const SphereBvh& bvh, const CameraParams& camera, int width, int height, int supersample = 1) {
  ViewHint hint;
  render_view(bvh, camera, width, height, supersample, nullptr, hint);
  return hint;
}

TEST(LiveBake, ConvergesToTheFileBakeByteForByte) {
  Fixture f;
  testing::TempDir dir("live-bake");
  tbb::task_arena arena(2);
  const std::string cli = (dir.path() / "cli.exr").string(), live_file = (dir.path() / "live.exr").string();
  arena.execute([&] {
    BakeProgress progress;
    bake_to_file(*f.bvh, f.crop, f.settings, progress, cli);
    LiveBake live(f.bvh, f.crop, f.settings, {});
    live.hint(1, frame_hint(*f.bvh, testing::looking_at_cut(), 96, 64));
    run_to_convergence(live);
    EXPECT_TRUE(live.converged());
    EXPECT_EQ(live.full(), f.bvh->size());
    live.write_file(live_file);
    // The TextureSet a converged live bake hands to sessions is the one loading the file gives.
    const TextureSet from_file = load_textures_for(cli, f.scene, f.crop, f.bvh->size());
    const TextureSet from_live = live.build_texture_set(kDefaultTextureTolerance, kDefaultTextureStorage);
    ASSERT_EQ(from_live.size(), from_file.size());
    for (std::uint32_t p = 0; p < from_file.size(); p += 7)
      for (float u : {0.03f, 0.4f, 0.77f})
        for (float v : {0.01f, 0.5f, 0.93f}) ASSERT_EQ(from_live.lookup(p, u, v), from_file.lookup(p, u, v)) << p;
  });
  EXPECT_EQ(testing::file_bytes(live_file), testing::file_bytes(cli));
}

TEST(LiveBake, TheFramesIdBufferIsScheduledBeforeAnyOtherParticle) {
  Fixture f;
  tbb::task_arena arena(2);
  arena.execute([&] {
    LiveBakeConfig config;
    config.estimate_batch = 64;  // many steps, so the order is observed between them
    config.full_batch = 32;
    LiveBake live(f.bvh, f.crop, f.settings, config);
    const ViewHint hint = frame_hint(*f.bvh, testing::looking_at_cut(), 96, 64);
    ASSERT_GT(hint.visible.size(), 100u);
    ASSERT_LT(hint.visible.size(), f.bvh->size() / 2);
    std::vector<std::uint8_t> visible(f.bvh->size(), 0);
    for (const auto& [p, pixels] : hint.visible) visible[p] = 1;
    live.hint(1, hint);
    bool all_visible_estimated = false, all_visible_full = false;
    int steps = 0;
    while (!all_visible_full) {
      ASSERT_TRUE(live.step(nullptr));
      ++steps;
      std::size_t visible_estimated = 0, visible_full = 0, others = 0;
      for (std::uint32_t p = 0; p < f.bvh->size(); ++p) {
        const LiveTextures::Level level = live.textures().level(p);
        if (!visible[p]) others += level != LiveTextures::Level::none;
        else visible_estimated += level != LiveTextures::Level::none, visible_full += level == LiveTextures::Level::full;
      }
      // No other particle gets anything before every visible one has its full texture, and no
      // visible particle gets its full texture before every visible one has an estimate.
      EXPECT_EQ(others, 0u) << "step " << steps;
      if (visible_full > 0) {
        EXPECT_TRUE(all_visible_estimated) << "step " << steps;
      }
      all_visible_estimated = visible_estimated == hint.visible.size();
      all_visible_full = visible_full == hint.visible.size();
    }
    EXPECT_GT(steps, 3);
    // Then the rest, nearest to the camera first: the next step's particles are nearer than
    // the farthest of the crop.
    ASSERT_TRUE(live.step(nullptr));
    const Vec3d eye = hint.eye;
    double nearest_rest = INFINITY, farthest = 0, nearest_baked = INFINITY;
    for (std::uint32_t p = 0; p < f.bvh->size(); ++p) {
      if (visible[p]) continue;
      const double d = length(Vec3d(f.bvh->centre(p)) - eye);
      farthest = std::max(farthest, d);
      nearest_rest = std::min(nearest_rest, d);
      if (live.textures().level(p) == LiveTextures::Level::full) nearest_baked = std::min(nearest_baked, d);
    }
    EXPECT_LT(nearest_baked, 0.5 * (nearest_rest + farthest));
  });
}

// A frame rendered with the live textures (four samples a pixel: each sample's texels count),
// and its hint with the texels it found not final.
Frame live_frame(const LiveBake& live, const CameraParams& camera, ViewHint& hint) {
  return render_view(live.bvh(), camera, 96, 64, 2, &live, hint);
}

// The texels pass: right after it the view's every sample reads final texels only, before any
// particle it does not show gets anything, and the partial rows it leaves still let the bake
// converge to the CLI's file byte for byte.
TEST(LiveBake, TheTexelsAViewReadsAreFinalFirst) {
  Fixture f;
  testing::TempDir dir("live-texels");
  tbb::task_arena arena(2);
  const std::string cli = (dir.path() / "cli.exr").string(), live_file = (dir.path() / "live.exr").string();
  arena.execute([&] {
    BakeProgress progress;
    bake_to_file(*f.bvh, f.crop, f.settings, progress, cli);
    LiveBakeConfig config;
    config.texels_batch = 16;  // many steps, so the order is observed between them
    config.reorder_interval = std::chrono::milliseconds(0);  // the second hint reorders at once
    LiveBake live(f.bvh, f.crop, f.settings, config);
    const CameraParams camera = testing::looking_at_cut();
    const ViewHint first = frame_hint(*f.bvh, camera, 96, 64, 2);
    live.hint(1, first);
    while (live.milestones() == 0) ASSERT_TRUE(live.step(nullptr));  // the visible particles' estimates
    ViewHint hint;
    const Frame estimated = live_frame(live, camera, hint);
    ASSERT_GT(estimated.live_samples, 1000u);
    EXPECT_EQ(estimated.live_exact_samples, 0u);
    ASSERT_FALSE(hint.demand.empty());
    live.hint(1, hint);
    ASSERT_EQ(hint.visible, first.visible);  // the same view: the estimates are done, the texels come next
    std::vector<std::uint8_t> visible(f.bvh->size(), 0);  // a pixel's first sample, or another one
    for (const auto& [p, pixels] : hint.visible) visible[p] = 1;
    for (const TexelDemand& d : hint.demand) visible[d.primitive] = 1;
    int steps = 0;
    for (; live.milestones() == 1; ++steps) {
      ASSERT_TRUE(live.step(nullptr));
      for (std::uint32_t p = 0; p < f.bvh->size(); ++p) {
        if (!visible[p]) {
          ASSERT_EQ(live.textures().level(p), LiveTextures::Level::none) << "step " << steps;
        }
      }
    }
    EXPECT_GT(steps, 3);
    std::size_t partial = 0;
    for (const auto& [p, pixels] : hint.visible) partial += live.textures().level(p) == LiveTextures::Level::partial;
    EXPECT_GT(partial, hint.visible.size() / 2) << "most visible particles need only some of their texels";
    ViewHint after;
    const Frame final_texels = live_frame(live, camera, after);
    EXPECT_EQ(final_texels.live_exact_samples, final_texels.live_samples);
    EXPECT_TRUE(final_texels.live_demand.empty());

    run_to_convergence(live);
    const Frame converged = live_frame(live, camera, after);
    EXPECT_EQ(converged.live_exact_samples, converged.live_samples);
    // The same pixels as the converged textures give, up to the gain (the brightest texel baked
    // so far maps to 1): within one 8-bit step.
    int worst = 0;
    for (std::size_t k = 0; k < converged.rgb.size(); ++k) worst = std::max(worst, std::abs(converged.rgb[k] - final_texels.rgb[k]));
    EXPECT_LE(worst, 1);
    live.write_file(live_file);
  });
  EXPECT_TRUE(testing::file_bytes(live_file) == testing::file_bytes(cli));
}

TEST(LiveBake, EstimatesComeFirstAndAreCloseToTheFullTexture) {
  Fixture f;
  tbb::task_arena arena(2);
  arena.execute([&] {
    LiveBakeConfig config;
    config.estimate_batch = 1u << 20;  // every estimate in one step
    LiveBake live(f.bvh, f.crop, f.settings, config);
    live.hint(1, ViewHint{{}, testing::looking_at_cut().eye, {}, false});  // no frame yet: estimates of all, nearest first
    ASSERT_TRUE(live.step(nullptr));
    EXPECT_EQ(live.estimated(), f.bvh->size());
    EXPECT_EQ(live.full(), 0u);
    std::vector<float> estimate;
    for (std::uint32_t p = 0; p < f.bvh->size(); ++p) {
      ASSERT_EQ(live.textures().level(p), LiveTextures::Level::estimate);
      estimate.push_back(live.textures().sampler().lookup(p, 0.3f, 0.4f));
    }
    run_to_convergence(live);
    const LiveTextures::Sampler full = live.textures().sampler();
    double error = 0;
    for (std::uint32_t p = 0; p < f.bvh->size(); ++p) {
      const float value = full.lookup(p, 0.3f, 0.4f);
      ASSERT_TRUE(std::isfinite(estimate[p]) && estimate[p] >= 0.f && estimate[p] <= 1.f);
      error += std::abs(value - estimate[p]);
    }
    // A 4x4 estimate of 9 rays a texel against the 8x8 texture of 9 rays: close on average, not equal.
    EXPECT_LT(error / static_cast<double>(f.bvh->size()), 0.12);
    EXPECT_GT(error, 0.0);
  });
}

TEST(LiveBake, AStopRequestEndsAStepWithinOneTask) {
  Fixture f;
  tbb::task_arena arena(2);
  arena.execute([&] {
    LiveBake live(f.bvh, f.crop, f.settings, {});
    std::atomic<bool> stop{true};
    EXPECT_TRUE(live.step(&stop));
    EXPECT_EQ(live.estimated(), 0u);
    EXPECT_EQ(live.rays(), 0u);
    // The skipped batch is not lost: without the stop the bake still converges to every particle.
    run_to_convergence(live);
    EXPECT_EQ(live.full(), f.bvh->size());
  });
}

std::vector<std::uint32_t> particles_of(const SphereBvh& bvh) {
  std::vector<std::uint32_t> out(bvh.size());
  for (std::uint32_t p = 0; p < bvh.size(); ++p) out[p] = bvh.particle(p);
  return out;
}

// The texels a bounded-ray bake of one crop gave a particle, reused for another crop where no
// added or removed particle is within reach, are exactly a fresh bake's: the reused bake writes
// the CLI's file of the new crop byte for byte, in both directions (particles removed, added).
TEST(LiveBake, BoundedReuseIsExact) {
  Fixture f;
  f.settings.max_distance = 1.5f;
  Crop narrower = f.crop;
  narrower.box->lo.x = -0.2;  // a slab less on the -x side
  const auto other = std::make_shared<SphereBvh>(bake_device(), f.scene, select(f.scene, narrower));
  testing::TempDir dir("live-reuse");
  tbb::task_arena arena(2);
  for (const bool removing : {true, false}) {
    const auto& from = removing ? f.bvh : other;
    const auto& to = removing ? other : f.bvh;
    const Crop& to_crop = removing ? narrower : f.crop;
    arena.execute([&] {
      LiveBake donor(from, removing ? f.crop : narrower, f.settings, {});
      run_to_convergence(donor);
      const std::vector<ReusePair> pairs = exact_reuse(f.scene, particles_of(*from), particles_of(*to), f.settings);
      EXPECT_GT(pairs.size(), to->size() / 3) << "most particles are far from the slab";
      EXPECT_LT(pairs.size(), std::min(from->size(), to->size()));
      LiveBake reused(to, to_crop, f.settings, {});
      EXPECT_EQ(reused.take_rows(*donor.rows(), pairs), pairs.size());
      EXPECT_EQ(reused.full(), pairs.size());
      run_to_convergence(reused);
      const std::string cli = (dir.path() / "cli.exr").string(), live = (dir.path() / "live.exr").string();
      BakeProgress progress;
      bake_to_file(*to, to_crop, f.settings, progress, cli);
      reused.write_file(live);
      EXPECT_EQ(testing::file_bytes(live), testing::file_bytes(cli)) << (removing ? "removing" : "adding") << " particles";
    });
  }
}

TEST(LiveBake, UnboundedRaysReuseNothing) {
  Fixture f;
  Crop narrower = f.crop;
  narrower.box->lo.x = -0.2;
  const SphereBvh other(bake_device(), f.scene, select(f.scene, narrower));
  EXPECT_TRUE(exact_reuse(f.scene, particles_of(*f.bvh), particles_of(other), f.settings).empty());
  // The same crop again: everything is the same with any rays.
  BakeSettings bounded = f.settings;
  bounded.max_distance = 4.f;
  EXPECT_EQ(exact_reuse(f.scene, particles_of(*f.bvh), particles_of(*f.bvh), bounded).size(), f.bvh->size());
}

TEST(LiveBake, ApproximateReuseTakesTheParticlesFarFromTheChange) {
  Fixture f;  // unbounded rays
  Crop narrower = f.crop;
  narrower.box->lo.x = -0.2;
  const SphereBvh other(bake_device(), f.scene, select(f.scene, narrower));
  const std::vector<std::uint32_t> from = particles_of(*f.bvh), to = particles_of(other);
  constexpr double kBeyond = 3.0;
  const std::vector<ReusePair> pairs = approximate_reuse(f.scene, from, to, f.settings, kBeyond);
  ASSERT_GT(pairs.size(), to.size() / 3);
  ASSERT_LT(pairs.size(), to.size());
  EXPECT_TRUE(approximate_reuse(f.scene, from, to, f.settings, 0.0).empty());
  EXPECT_TRUE(approximate_reuse(f.scene, from, to, f.settings, INFINITY).empty());
  // Against every particle the change removed, by brute force: a kept one's surface is farther
  // than kBeyond of its radii from all of theirs, and a particle of both crops that is not kept
  // is within that of one (up to the rule's 1e-3 and 1e-4 margins).
  std::vector<std::uint8_t> kept(to.size(), 0), in_target(f.scene.size(), 0);
  for (const std::uint32_t i : to) in_target[i] = 1;
  for (const ReusePair& pair : pairs) {
    ASSERT_EQ(from[pair.donor], to[pair.target]);
    kept[pair.target] = 1;
  }
  for (std::uint32_t t = 0; t < to.size(); ++t) {
    const Vec3d c(f.scene.local_position(to[t]));
    const double r = f.scene.radius(to[t]);
    double gap = INFINITY;  // from its surface to the nearest removed sphere's, in its radii
    for (const std::uint32_t j : from)
      if (!in_target[j]) gap = std::min(gap, (length(c - Vec3d(f.scene.local_position(j))) - f.scene.radius(j) - r) / r);
    if (kept[t]) {
      EXPECT_GT(gap, kBeyond) << t;
    } else {
      EXPECT_LT(gap, kBeyond + 5e-3) << t;
    }
  }
}

TEST(LiveBake, StandInsAreShownBakedLastAndTheBakeStillConvergesToTheFile) {
  Fixture f;  // unbounded rays: the stand-ins are not the new crop's texels
  Crop narrower = f.crop;
  narrower.box->lo.x = -0.2;
  const auto to = std::make_shared<SphereBvh>(bake_device(), f.scene, select(f.scene, narrower));
  testing::TempDir dir("live-stand-ins");
  tbb::task_arena arena(2);
  arena.execute([&] {
    LiveBake donor(f.bvh, f.crop, f.settings, {});
    run_to_convergence(donor);
    const std::vector<ReusePair> pairs = approximate_reuse(f.scene, particles_of(*f.bvh), particles_of(*to), f.settings, 3.0);
    ASSERT_GT(pairs.size(), to->size() / 3);
    LiveBakeConfig config;
    config.full_batch = 32;  // many steps, so the order is observed between them
    LiveBake live(to, narrower, f.settings, config);
    EXPECT_EQ(live.take_provisional_rows(*donor.rows(), pairs), pairs.size());
    EXPECT_EQ(live.provisional(), pairs.size());
    EXPECT_EQ(live.full(), 0u);
    EXPECT_EQ(live.estimated(), pairs.size());
    std::vector<std::uint8_t> stand_in(to->size(), 0);
    const LiveTextures::Sampler sampler = live.textures().sampler();
    float brightest = 0.f;
    for (const ReusePair& pair : pairs) {
      stand_in[pair.target] = 1;
      ASSERT_EQ(live.textures().level(pair.target), LiveTextures::Level::partial);
      const auto exact = live.textures().exact_texels(pair.target);
      EXPECT_TRUE(std::all_of(exact.begin(), exact.end(), [](std::uint64_t w) { return w == 0; })) << "no texel is final yet";
      std::uint32_t missing = 0;
      brightest = std::max(brightest, sampler.lookup(pair.target, 0.3f, 0.4f, &missing));
      EXPECT_NE(missing, LiveTextures::kExact) << "a stand-in's texels are still to bake";
    }
    EXPECT_GT(brightest, 0.5f) << "stand-ins show their texture before anything is baked";

    // A view: its particles first (stand-ins among them), then every particle without one, then
    // the stand-ins no view shows.
    ViewHint hint;
    render_view(*to, testing::looking_at_cut(), 96, 64, 1, nullptr, hint);
    std::vector<std::uint8_t> visible(to->size(), 0);
    for (const auto& [p, pixels] : hint.visible) visible[p] = 1;
    live.hint(1, hint);
    std::size_t hidden_stand_ins = 0;
    for (std::uint32_t p = 0; p < to->size(); ++p) hidden_stand_ins += stand_in[p] && !visible[p];
    ASSERT_GT(hidden_stand_ins, 100u);
    int steps = 0;
    for (bool more = true; more; ++steps) {
      ASSERT_LT(steps, 100000);
      more = live.step(nullptr);
      std::size_t others_left = 0, stand_ins_full = 0;
      for (std::uint32_t p = 0; p < to->size(); ++p) {
        if (visible[p]) continue;
        const bool full = live.textures().level(p) == LiveTextures::Level::full;
        if (stand_in[p]) stand_ins_full += full;
        else others_left += !full;
      }
      if (stand_ins_full > 0) {
        EXPECT_EQ(others_left, 0u) << "step " << steps << ": a stand-in was baked before a particle with none";
      }
    }
    EXPECT_GT(steps, 4);
    EXPECT_EQ(live.full(), to->size());
    const std::string cli = (dir.path() / "cli.exr").string(), file = (dir.path() / "live.exr").string();
    BakeProgress progress;
    bake_to_file(*to, narrower, f.settings, progress, cli);
    live.write_file(file);
    EXPECT_EQ(testing::file_bytes(file), testing::file_bytes(cli)) << "every stand-in was baked again";
  });
}

TEST(LiveBake, StepReuseKeepsTheTexturesOfWhatDidNotMoveExactly) {
  testing::TempDir dir("live-step-reuse");
  const std::string path = (dir.path() / "run.lammpstrj").string();
  testing::write_all(path, testing::two_step_dump(testing::live_fireball(3000)));
  SeriesOptions options;
  options.keep_index = false;
  const SceneSeries series(path, options);
  ASSERT_EQ(series.size(), 2u);
  const Scene before = series.load_step(0).scene, after = series.load_step(1).scene;
  ASSERT_EQ(before.origin(), after.origin());
  BakeSettings settings = testing::small_live_settings();
  settings.max_distance = 1.5f;
  const auto from = std::make_shared<SphereBvh>(bake_device(), before, select(before, Crop{}));
  const auto to = std::make_shared<SphereBvh>(bake_device(), after, select(after, Crop{}));
  tbb::task_arena arena(2);
  arena.execute([&] {
    LiveBake donor(from, Crop{}, settings, {});
    run_to_convergence(donor);
    const std::vector<ReusePair> pairs = step_reuse(before, particles_of(*from), after, particles_of(*to), settings);
    EXPECT_GT(pairs.size(), to->size() / 2) << "the outer particles are far from the ones that moved";
    EXPECT_LT(pairs.size(), to->size() * 9 / 10);
    LiveBake reused(to, Crop{}, settings, {});
    EXPECT_EQ(reused.take_rows(*donor.rows(), pairs), pairs.size());
    run_to_convergence(reused);
    const std::string cli = (dir.path() / "cli.exr").string(), live = (dir.path() / "live.exr").string();
    BakeProgress progress;
    bake_to_file(*to, Crop{}, settings, progress, cli);
    reused.write_file(live);
    EXPECT_EQ(testing::file_bytes(live), testing::file_bytes(cli)) << "a reused texture is the one a fresh bake gives";
  });
  // Unbounded rays, or a flow in which everything moves (the generator's swirl): nothing to reuse.
  EXPECT_TRUE(step_reuse(before, particles_of(*from), after, particles_of(*to), testing::small_live_settings()).empty());
  const Scene swirled = flow_step(before, 1);
  const SphereBvh all(bake_device(), swirled, select(swirled, Crop{}));
  EXPECT_TRUE(step_reuse(before, particles_of(*from), swirled, particles_of(all), settings).empty());
}

TEST(LiveBake, RefusesBakedLight) {
  Fixture f;
  BakeSettings s = f.settings;
  s.light = BakedLight{};
  EXPECT_THROW(LiveBake(f.bvh, f.crop, s, {}), InputError);
}

}  // namespace
}  // namespace vicinity
