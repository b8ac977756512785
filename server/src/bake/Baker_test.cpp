// The bake against geometry: an isolated sphere, the analytic occlusion of a sphere by another,
// inside texels of overlapping spheres, determinism and the extreme cases.
#include "bake/BakeTesting.h"
#include "bake/Baker.h"

#include <gtest/gtest.h>
#include <unistd.h>
#include <tbb/task_arena.h>

#include <array>
#include <cmath>
#include <numbers>

#include "bake/TexelSampler.h"
#include "math/Rng.h"
#include "scene/SceneBuilder.h"
#include "textures/UvMapping.h"

namespace vicinity {
namespace {

using testing::bake_all;
using testing::expected_texel;
using testing::Baked;
Scene scene_of(const std::vector<std::array<double, 4>>& balls) { return testing::spheres(balls); }

TEST(Baker, IsolatedSphereIsFullyVisibleEverywhere) {
  BakeSettings s;
  s.samples = 16;
  const Baked b = bake_all(scene_of({{0, 0, 0, 1}}), s);
  ASSERT_EQ(b.ao.size(), 256u);
  for (float v : b.ao) EXPECT_EQ(v, 1.f);
  EXPECT_EQ(b.result.rays, 256u * 16);
  EXPECT_EQ(b.result.ao_max, 1.f);
}

TEST(Baker, TwoSpheresMatchTheAnalyticOcclusion) {
  // Unit sphere at the origin, a unit occluder 3 above it: seen from A's top, alpha = 30 degrees.
  const Vec3d occluder{0, 0, 3};
  BakeSettings s;
  s.samples = 400;  // 20 x 20 jittered
  s.resolution = 16;
  const Baked b = bake_all(scene_of({{0, 0, 0, 1}, {occluder.x, occluder.y, occluder.z, 1}}), s);
  // Each ray is 0 or 1, so a texel's standard error is at most sqrt(V (1 - V) / S); jittered
  // sampling only lowers it. Per texel allow 5 of those (plus the 1e-3 r origin offset's effect);
  // over all texels the RMS error must be within 1.2 of them.
  double squared = 0, variance = 0;
  int checked = 0, occluded_texels = 0;
  for (int j = 0; j < 16; ++j)
    for (int i = 0; i < 16; ++i) {
      const double expected = expected_texel(i, j, 16, occluder, 1.0);
      if (expected < 0) continue;
      const double got = b.ao[static_cast<std::size_t>(j * 16 + i)];
      const double sigma = std::sqrt(std::max(expected * (1 - expected), 1e-4) / s.samples);
      EXPECT_NEAR(got, expected, 5 * sigma + 2e-3) << "texel " << i << "," << j;
      squared += (got - expected) * (got - expected);
      variance += sigma * sigma;
      ++checked;
      occluded_texels += expected < 0.99;
    }
  EXPECT_GT(checked, 150);
  EXPECT_GT(occluded_texels, 20);
  EXPECT_LT(std::sqrt(squared / checked), 1.2 * std::sqrt(variance / checked));
}

// Overlapping spheres: texels whose centre is inside the other sphere are inside, exactly, and
// take their outside neighbours' values, so lookups along the intersection circle do not darken.
TEST(Baker, OverlappingSpheresClassifyAndDilateInsideTexels) {
  const double distance = 1.2;
  const Baked b = bake_all(scene_of({{0, 0, 0, 1}, {distance, 0, 0, 1}}), [] { BakeSettings s; s.samples = 25; return s; }());
  int inside = 0;
  for (int j = 0; j < 16; ++j)
    for (int i = 0; i < 16; ++i) {
      const Vec3d p = direction_of_uv((i + 0.5) / 16, (j + 0.5) / 16);  // on sphere 0
      const bool expected = length(p - Vec3d(distance, 0, 0)) < 1.0;
      const std::size_t k = static_cast<std::size_t>(j * 16 + i);
      EXPECT_EQ(b.inside[k], expected ? 1 : 0) << i << "," << j;
      inside += expected;
    }
  EXPECT_GT(inside, 10);
  // Every inside texel holds an average of outside ones: never the dark 0 of an unfilled texel.
  for (std::size_t k = 0; k < 256; ++k)
    if (b.inside[k]) {
      EXPECT_GT(b.ao[k], 0.1f) << k;
    }
  EXPECT_EQ(b.result.inside_texels, static_cast<std::uint64_t>(2 * inside));  // symmetric
}

// The 2004 method's back-face test finds the same inside texels except along the intersection
// circle, where a texel is partly inside: it then decides by the fraction of its rays.
TEST(Baker, BackFaceInsideTestAgreesWithTheExactOneAwayFromTheIntersectionCircle) {
  const double distance = 1.2;
  const Scene scene = scene_of({{0, 0, 0, 1}, {distance, 0, 0, 1}});
  // 9 rays: fewer than a packet's 16 lanes (Debian's Embree aborted on the unused lanes' garbage).
  for (const int samples : {49, 9}) {
    SCOPED_TRACE(samples);
    BakeSettings s;
    s.samples = samples;
    s.inside_test = InsideTest::back_faces;
    const Baked b = bake_all(scene, s);
    int inside = 0, checked = 0;
    for (int j = 0; j < 16; ++j)
      for (int i = 0; i < 16; ++i) {
        // Fully inside or fully outside: all four corners of the texel on the same side.
        int corners_inside = 0;
        for (int c = 0; c < 4; ++c)
          corners_inside += length(direction_of_uv(static_cast<double>(i + c % 2) / 16, static_cast<double>(j + c / 2) / 16) -
                                   Vec3d(distance, 0, 0)) < 1.0;
        if (corners_inside % 4 != 0) continue;
        ++checked;
        const std::size_t k = static_cast<std::size_t>(j * 16 + i);
        EXPECT_EQ(b.inside[k], corners_inside == 4 ? 1 : 0) << i << "," << j;
        inside += corners_inside == 4;
      }
    EXPECT_GT(inside, 4);
    EXPECT_GT(checked, 200);
    for (std::size_t k = 0; k < 256; ++k) {
      EXPECT_TRUE(std::isfinite(b.ao[k]));
      if (b.inside[k]) {
        EXPECT_GT(b.ao[k], 0.1f) << k;  // dilated
      }
    }
    // Far from the other sphere (its antipode, u = 0.5 on the equator) nothing is occluded.
    EXPECT_NEAR(b.ao[8 * 16 + 8], 1.f, 1e-6f);
  }
}

TEST(Baker, SameResultOnOneAndTwoThreadsAndForAnyChunking) {
  std::vector<std::array<double, 4>> balls;
  Rng rng(3, 0);
  for (int k = 0; k < 300; ++k) balls.push_back({rng.uniform_double(), rng.uniform_double(), rng.uniform_double(), 0.08});
  BakeSettings s;
  s.samples = 9;
  s.resolution = 8;
  const Scene scene = scene_of(balls);
  const Baked one = bake_all(scene, s, 1), two = bake_all(scene, s, 2);
  EXPECT_EQ(one.ao, two.ao);
  EXPECT_EQ(one.inside, two.inside);
}

// The distributed bake's entry point: ranges baked out of order, of uneven sizes, on one thread,
// give exactly the rows of a whole bake on two (with the light, the probe and dilation on).
TEST(Baker, ChunkBakerGivesTheSameRowsForAnyRangesInAnyOrder) {
  std::vector<std::array<double, 4>> balls;
  Rng rng(5, 0);
  for (int k = 0; k < 200; ++k) balls.push_back({rng.uniform_double(), rng.uniform_double(), rng.uniform_double(), 0.09});
  BakeSettings s;
  s.samples = 9;
  s.resolution = 8;
  s.hidden_probe = 2;
  s.light = BakedLight{{0.3, 0.2, 1.0}, 0.8f};
  const Scene scene = scene_of(balls);
  const Baked whole = bake_all(scene, s, 2);
  ASSERT_GT(whole.result.inside_texels, 0u);  // dilation ran
  const std::size_t texels = 64;
  std::vector<float> ao(whole.ao.size(), -1.f), light(whole.light.size(), -1.f);
  std::vector<std::uint8_t> inside(whole.inside.size(), 7);
  tbb::task_arena arena(1);
  arena.execute([&] {
    const SphereBvh bvh(testing::bake_device(), scene, select(scene, {}));
    ChunkBaker baker(bvh, s);
    BakeProgress progress;
    const std::vector<std::pair<std::uint64_t, std::size_t>> ranges = {{137, 63}, {0, 1}, {64, 73}, {1, 63}};
    for (const auto& [first, count] : ranges) {
      std::uint64_t seen_first = 0;
      std::size_t seen_count = 0;
      ASSERT_TRUE(baker.bake(first, count, progress,
                             [&](std::uint64_t f, std::size_t c, std::span<const float> a, std::span<const std::uint8_t> in,
                                 std::span<const float> l) {
                               seen_first = f, seen_count = c;
                               ASSERT_EQ(a.size(), c * texels);
                               ASSERT_EQ(l.size(), c * texels);
                               std::copy(a.begin(), a.end(), ao.begin() + static_cast<std::ptrdiff_t>(f * texels));
                               std::copy(in.begin(), in.end(), inside.begin() + static_cast<std::ptrdiff_t>(f * texels));
                               std::copy(l.begin(), l.end(), light.begin() + static_cast<std::ptrdiff_t>(f * texels));
                             }));
      EXPECT_EQ(seen_first, first);
      EXPECT_EQ(seen_count, count);
    }
    EXPECT_EQ(progress.particles_done.load(), 200u);
    EXPECT_EQ(progress.rays.load(), whole.result.rays);
    EXPECT_THROW(baker.bake(190, 11, progress, [](auto...) {}), std::out_of_range);
  });
  EXPECT_EQ(ao, whole.ao);
  EXPECT_EQ(inside, whole.inside);
  EXPECT_EQ(light, whole.light);
}

TEST(Baker, BuriedParticlesAndExtremeScenesStayFinite) {
  // A small sphere inside a big one: all its texels are inside and it becomes dark; the big one
  // sees the inner sphere nowhere (it is inside it).
  const Baked nested = bake_all(scene_of({{0, 0, 0, 2}, {0.1, 0, 0, 0.5}}), [] { BakeSettings s; s.samples = 4; return s; }());
  for (std::size_t k = 256; k < 512; ++k) {
    EXPECT_EQ(nested.inside[k], 1);
    EXPECT_EQ(nested.ao[k], 0.f);
  }
  // Radii over four orders of magnitude, far from the origin, coincident spheres.
  std::vector<std::array<double, 4>> balls;
  Rng rng(4, 0);
  for (int k = 0; k < 200; ++k)
    balls.push_back({1e6 + rng.uniform_double(), 1e6 + rng.uniform_double(), 1e6, std::pow(10.0, -4 + 4 * rng.uniform_double())});
  balls.push_back(balls.front());
  BakeSettings s;
  s.samples = 4;
  s.resolution = 4;
  s.background.sky = true;
  const Baked extreme = bake_all(scene_of(balls), s);
  for (float v : extreme.ao) {
    ASSERT_TRUE(std::isfinite(v));
    ASSERT_GE(v, 0.f);
    ASSERT_LE(v, 1.f);
  }
}

TEST(Baker, SkyBackgroundIsBrighterOnTop) {
  BakeSettings s;
  s.samples = 64;
  s.background.sky = true;
  s.background.top = 1.f;
  s.background.bottom = 0.f;
  const Baked b = bake_all(scene_of({{0, 0, 0, 1}}), s);
  const float top = b.ao[0 * 16 + 3], bottom = b.ao[15 * 16 + 3];  // first and last latitude rows
  // Cosine-weighted mean of (1 + d.z) / 2 over the hemisphere of n = +-z: (1 +- 2/3) / 2.
  EXPECT_NEAR(top, 5.0 / 6.0, 0.02);
  EXPECT_NEAR(bottom, 1.0 / 6.0, 0.02);
}

TEST(Baker, InvalidSettingsAreErrorsNamingTheField) {
  const Scene scene = scene_of({{0, 0, 0, 1}});
  BakeSettings s;
  s.resolution = 0;
  EXPECT_THROW(bake_all(scene, s), InputError);
  s = {};
  s.samples = 0;
  try {
    bake_all(scene, s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("samples must be"), std::string::npos);
  }
}

}  // namespace
}  // namespace vicinity

#include <filesystem>

#include "textures/TextureFile.h"

namespace vicinity {
namespace {

TEST(Baker, TextureFileRoundTripIsExactToHalfPrecision) {
  BakeSettings s;
  s.samples = 9;
  const Scene scene = scene_of({{0, 0, 0, 1}, {1.5, 0, 0, 1}, {0, 3, 0, 0.5}});
  const Baked baked = bake_all(scene, s);
  const auto path = (std::filesystem::temp_directory_path() / ("vicinity-bake-roundtrip-" + std::to_string(::getpid()) + ".exr")).string();
  TextureFileInfo info;
  info.particles = scene.size();
  info.resolution = s.resolution;
  info.samples = s.samples;
  {
    TextureFileWriter writer(path, info);
    writer.append(baked.ao, baked.inside);
    writer.commit();
  }
  const TextureFileData back = read_texture_file(path);
  std::filesystem::remove(path);
  // The file keeps half precision (docs/BAKING.md): each value rounded once, the flags exact.
  std::vector<float> stored(baked.ao.size());
  for (std::size_t k = 0; k < stored.size(); ++k) stored[k] = stored_texture_value(baked.ao[k]);
  EXPECT_EQ(back.ao, stored);  // bit for bit
  EXPECT_EQ(back.inside, baked.inside);
  EXPECT_EQ(back.info.ao_max, stored_texture_value(baked.result.ao_max));
}

}  // namespace
}  // namespace vicinity

namespace vicinity {
namespace {

// Culling by the near neighbours answers most rays of a dense scene without Embree, and never
// differently from Embree (up to grazing rays: none here).
TEST(Baker, NeighbourCullingIsExactAndAnswersMostRaysOfADenseScene) {
  std::vector<std::array<double, 4>> lattice;
  for (int z = 0; z < 6; ++z)
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 6; ++x) lattice.push_back({2.0 * x, 2.0 * y, 2.0 * z, 1.0});  // touching
  const Scene scene = scene_of(lattice);
  BakeSettings s;
  s.samples = 9;
  s.resolution = 8;
  s.neighbour_culling = false;
  const Baked embree = bake_all(scene, s);
  s.neighbour_culling = true;
  const Baked culled = bake_all(scene, s);
  EXPECT_EQ(culled.ao, embree.ao);
  EXPECT_GT(culled.result.culled_rays, culled.result.rays / 2);
  s.verify_culling = true;
  const Baked verified = bake_all(scene, s);
  EXPECT_EQ(verified.result.culling_disagreements, 0u);
  EXPECT_EQ(verified.ao, embree.ao);
}

}  // namespace
}  // namespace vicinity

#include "scene/Generators.h"

namespace vicinity {
namespace {

// Leaving out hidden particles is an approximation: a particle that lets a few rays escape can
// look hidden to the probe. What it must do: leave every other particle bit-identical to the full
// bake, save rays, and add little error over the set (RMSE below 0.02 here, S = 49 vs a 4-ray
// probe; the benchmark reports it for real scenes).
TEST(Baker, HiddenParticleProbeLeavesOutOnlyDarkParticles) {
  GeneratorParams p;
  p.count = 4000;
  const Scene ball = generate(GeneratorKind::Fireball, p);  // overlapping jittered lattice: a closed ball
  BakeSettings s;
  s.samples = 49;
  s.resolution = 8;
  const Baked full = bake_all(ball, s);
  s.hidden_probe = 4;
  const Baked probed = bake_all(ball, s);
  ASSERT_GT(probed.result.hidden_particles, 100u);
  EXPECT_LT(probed.result.rays, full.result.rays);
  const std::size_t texels = 64;
  double squared = 0, left_out_mean = 0;
  std::size_t hidden = 0;
  for (std::size_t k = 0; k < ball.size(); ++k) {
    const auto a = full.ao.begin() + static_cast<std::ptrdiff_t>(k * texels), b = probed.ao.begin() + static_cast<std::ptrdiff_t>(k * texels);
    if (std::all_of(b, b + texels, [](float v) { return v == 0.f; })) {
      ++hidden;
      for (std::size_t t = 0; t < texels; ++t) {
        const double v = a[static_cast<std::ptrdiff_t>(t)];
        squared += v * v;
        left_out_mean += v;
      }
    } else {
      ASSERT_TRUE(std::equal(a, a + texels, b)) << "particle " << k;
    }
  }
  EXPECT_GE(hidden, probed.result.hidden_particles);
  EXPECT_LT(std::sqrt(squared / static_cast<double>(full.ao.size())), 0.02);
  EXPECT_LT(left_out_mean / static_cast<double>(hidden * texels), 0.01);  // left-out particles are dark on average
}

}  // namespace
}  // namespace vicinity

namespace vicinity {
namespace {

TEST(Baker, AdaptiveSamplingStopsAtTheToleranceAndSavesRays) {
  BakeSettings s;
  s.samples = 400;
  s.adaptive_tolerance = 0.01f;
  // Nothing occludes an isolated sphere: zero variance, every texel stops at the minimum.
  const Baked isolated = bake_all(scene_of({{0, 0, 0, 1}}), s);
  EXPECT_EQ(isolated.result.rays, 256u * 16);
  for (float v : isolated.ao) EXPECT_EQ(v, 1.f);
  // The analytic pair: fewer rays than 400 per texel at a bounded error. Not the tolerance itself:
  // texels near V = 0.75 would need ~1900 rays for a standard error of 0.01 and stop at the 400
  // cap, and a texel near V = 1 whose first 16 rays all escape stops at 1 (the known bias of
  // stopping on an estimated error). The benchmark reports the trade-off.
  const Vec3d occluder{0, 0, 3};
  const Baked adaptive = bake_all(scene_of({{0, 0, 0, 1}, {occluder.x, occluder.y, occluder.z, 1}}), s);
  EXPECT_LT(adaptive.result.rays, 2u * 256 * 400 / 2);
  double squared = 0;
  int checked = 0;
  for (int j = 0; j < 16; ++j)
    for (int i = 0; i < 16; ++i) {
      const double expected = expected_texel(i, j, 16, occluder, 1.0);
      if (expected < 0) continue;
      const double d = adaptive.ao[static_cast<std::size_t>(j * 16 + i)] - expected;
      squared += d * d;
      ++checked;
    }
  EXPECT_LT(std::sqrt(squared / checked), 0.04);  // S = 1 gives 0.18, S = 16 gives 0.031
}

}  // namespace
}  // namespace vicinity

namespace vicinity {
namespace {

// The probe asks whether rays escape, not whether light comes back: under a black background an
// isolated sphere is not hidden (its texels are 0 because the sky is, and it is still baked).
TEST(Baker, ProbeDoesNotMistakeADarkBackgroundForCover) {
  BakeSettings s;
  s.samples = 4;
  s.hidden_probe = 4;
  s.background.uniform = 0.f;
  const Baked b = bake_all(scene_of({{0, 0, 0, 1}}), s);
  EXPECT_EQ(b.result.hidden_particles, 0u);
  // The bake's 4 rays a texel, and of the probe's 1024 only the first packet of 16: every ray of
  // an isolated sphere escapes, and the probe stops at the first that does.
  EXPECT_EQ(b.result.rays, 256u * 4 + OcclusionPacket::kLanes);
}

}  // namespace
}  // namespace vicinity
