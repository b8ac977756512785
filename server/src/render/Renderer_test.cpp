// Analytic render tests: what geometry says each pixel must show, asserted pixel by pixel.
#include "render/Renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numbers>
#include <set>

#include "render/RenderTesting.h"
#include "trace/SphereIntersect.h"

namespace vicinity {
namespace {

using testing::Ball;
using testing::random_balls;
using testing::render_on;
using testing::scene_of;
using testing::looking;
using testing::small_settings;


// A sphere of radius r at distance d on the axis of a pinhole camera is a disc of radius
// f tan(asin(r / d)) pixels, f = (H / 2) / tan(fov / 2) (shared/REFERENCE.md).
TEST(Renderer, SingleSphereCoversTheAnalyticDiscAndItsDepth) {
  const double r = 1.0, d = 10.0, fov = 30.0;
  const int size = 201;
  const Scene scene = scene_of({{0, 0, 0, r}});
  const Frame f = render_on(2, scene, looking({0, 0, d}, {0, 0, 0}, fov, {0, 1, 0}), small_settings(size, size));
  const double focal = 0.5 * size / std::tan(0.5 * fov * std::numbers::pi / 180);
  const double disc = focal * std::tan(std::asin(r / d));
  int checked = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double rho = std::hypot(x + 0.5 - 0.5 * size, y + 0.5 - 0.5 * size);
      const bool hit = f.particles[static_cast<std::size_t>(y) * size + x] != kNoParticle;
      if (rho < disc - 1.0) {
        ASSERT_TRUE(hit) << x << "," << y;
        ++checked;
      }
      if (rho > disc + 1.0) {
        ASSERT_FALSE(hit) << x << "," << y;
        ++checked;
      }
    }
  // Only the ring disc +- 1 pixel (area 4 pi disc) is left unchecked.
  EXPECT_GT(checked, size * size - static_cast<int>(4 * std::numbers::pi * disc) - 8);
  const float centre_depth = f.depth[static_cast<std::size_t>(size / 2) * size + size / 2];
  EXPECT_NEAR(centre_depth, d - r, 1e-5 * (d - r));
  EXPECT_TRUE(std::isinf(f.depth[0]));
}

// A small sphere B above a large sphere A, light from straight above: a point of A is in shadow
// exactly when the ray from it towards the light meets B. Checked for every pixel showing A,
// except those within 2% of the shadow boundary.
TEST(Renderer, ShadowFallsWhereGeometrySays) {
  const Vec3d b_centre{0, 0, 2.5};
  const double b_radius = 0.5;
  const Scene scene = scene_of({{0, 0, 0, 1.0, 0.f}, {b_centre.x, b_centre.y, b_centre.z, b_radius, 1.f}});
  const CameraParams camera = looking({6, 0, 4}, {0, 0, 0.5}, 40, {0, 0, 1});
  RenderSettings settings = small_settings(160, 120);
  settings.shading.light_direction = Vec3d(0, 0, 1);
  settings.shading.shadows = true;
  const Frame f = render_on(2, scene, camera, settings);
  const Camera cam(camera, settings.width, settings.height);
  int shadowed = 0, lit = 0;
  for (int y = 0; y < settings.height; ++y)
    for (int x = 0; x < settings.width; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * settings.width + x;
      if (f.particles[p] != 0) continue;
      Vec3d o, d;
      cam.ray(x + 0.5, y + 0.5, scene.origin(), o, d);
      const SphereHit h = intersect_sphere(o, d, Vec3d(scene.local_position(0)), 1.0);
      ASSERT_TRUE(h.hit);
      if (h.normal.z < 0.05) continue;  // faces away from the light anyway
      const Vec3d point = Vec3d(scene.local_position(0)) + h.offset;
      const Vec3d to_b = Vec3d(scene.local_position(1)) - point;
      const double axis_distance = std::hypot(to_b.x, to_b.y);  // light along +z
      if (std::abs(axis_distance - b_radius) < 0.02) continue;
      const bool expect_shadow = axis_distance < b_radius;
      // Base colour x (ambient + diffuse n.l): shadowed pixels keep only the ambient 0.3.
      const float green = f.linear_rgb[3 * p + 1];
      const float ambient_only = 0.3f * srgb_to_linear(settings.shading.particle_srgb.y);
      const bool is_shadow = std::abs(green - ambient_only) < 1e-4f;
      ASSERT_EQ(is_shadow, expect_shadow) << x << "," << y << " normal.z " << h.normal.z;
      (expect_shadow ? shadowed : lit)++;
    }
  EXPECT_GT(shadowed, 50);
  EXPECT_GT(lit, 50);
}

// A 5x5 grid of spheres seen from above: the ids that appear are exactly the crop's.
TEST(Renderer, CropsRemoveExactlyTheExpectedParticles) {
  std::vector<Ball> grid;
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) grid.push_back({3.0 * i, 3.0 * j, 0, 1.0, static_cast<float>(5 * j + i)});
  const Scene scene = scene_of(grid);
  CameraParams camera = looking({6, 6, 20}, {6, 6, 0}, 30, {0, 1, 0});
  camera.ortho_height = 16;
  const auto seen = [&](const Crop& crop) {
    const Frame f = render_on(2, scene, camera, small_settings(128, 128), crop);
    std::set<std::uint32_t> ids;
    for (std::uint32_t p : f.particles)
      if (p != kNoParticle) ids.insert(p);
    return ids;
  };
  std::set<std::uint32_t> all;
  for (std::uint32_t i = 0; i < 25; ++i) all.insert(i);
  EXPECT_EQ(seen({}), all);

  Crop box;
  box.box = Bounds3d({-1, -1, -1}, {4.5, 7.5, 1});  // columns 0-1, rows 0-2
  EXPECT_EQ(seen(box), (std::set<std::uint32_t>{0, 1, 5, 6, 10, 11}));
  Crop range;
  range.attribute = AttributeRange{"value", 7.f, 12.f};
  EXPECT_EQ(seen(range), (std::set<std::uint32_t>{7, 8, 9, 10, 11, 12}));
  Crop both = box;
  both.attribute = range.attribute;
  EXPECT_EQ(seen(both), (std::set<std::uint32_t>{10, 11}));
}

// A unit sphere in front of a radius-3 sphere, seen orthographically along the axis: the front
// sphere's silhouette is a depth step of `step` (from its rim at z = 0 to the back sphere
// beneath it). It is an edge for thresholds below the step's response and not far above it.
TEST(Renderer, EdgesAppearAtAKnownDepthStepOnlyBelowItsThreshold) {
  const double back_z = -7.0;  // the back sphere's surface under the rim is at back_z + sqrt(9 - 1)
  const double step = -(back_z + std::sqrt(8.0));
  const Scene scene = scene_of({{0, 0, 0, 1.0}, {0, 0, back_z, 3.0}});
  CameraParams camera = looking({0, 0, 10}, {0, 0, 0});
  camera.ortho_height = 8;
  const int size = 200;  // 0.04 scene units per pixel
  const double mean_radius = 2.0;
  const auto ring_edges = [&](double threshold_in_radii) {
    RenderSettings s = small_settings(size, size);
    s.edges.enabled = true;
    s.edges.threshold = static_cast<float>(threshold_in_radii);
    const Frame f = render_on(1, scene, camera, s);
    int on_ring = 0, inside = 0;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const double rho = std::hypot(x + 0.5 - 0.5 * size, y + 0.5 - 0.5 * size) * 8.0 / size;  // scene units
        const std::uint8_t e = f.edges[static_cast<std::size_t>(y) * size + x];
        if (rho < 0.8) inside += e > 0;                    // the front sphere's face: no edge
        if (rho > 0.95 && rho < 1.1) on_ring += e > 0;     // its silhouette against the back sphere
      }
    return std::pair{on_ring, inside};
  };
  // The response there is (number of near neighbours, 3 to 5) x step.
  const auto [low_ring, low_inside] = ring_edges(2.0 * step / mean_radius);
  EXPECT_GT(low_ring, static_cast<int>(0.8 * 2 * std::numbers::pi * size / 8.0));  // the whole circle
  EXPECT_EQ(low_inside, 0);
  const auto [high_ring, high_inside] = ring_edges(6.0 * step / mean_radius);
  EXPECT_EQ(high_ring, 0);
  EXPECT_EQ(high_inside, 0);
}

TEST(Renderer, ThresholdChangeReusesTheDepthBuffer) {
  const Scene scene = scene_of({{0, 0, 0, 1.0}, {0.5, 0, -3, 1.5}});
  tbb::task_arena arena(2);
  arena.execute([&] {
    const SphereBvh bvh(testing::device(), scene, select(scene, {}));
    Renderer renderer;
    RenderSettings s = small_settings(64, 64);
    s.edges.enabled = true;
    s.edges.threshold = 0.5f;
    const Frame first = renderer.render(bvh, looking({0, 0, 10}, {0, 0, 0}), s);
    EdgeSettings other = s.edges;
    other.threshold = 40.f;
    const auto relaxed = renderer.edges(other);
    s.edges = other;
    const Frame rerendered = renderer.render(bvh, looking({0, 0, 10}, {0, 0, 0}), s);
    EXPECT_EQ(relaxed, rerendered.edges);
    EXPECT_NE(relaxed, first.edges);
  });
}

// A cancelled render and one past its deadline throw RenderStopped with their reason; the
// Renderer then renders the next frame exactly as a fresh one would.
TEST(Renderer, StoppedRendersThrowAndLeaveTheRendererUsable) {
  const Scene scene = scene_of({{0, 0, 0, 1.0}, {0.5, 0, -3, 1.5}});
  tbb::task_arena arena(2);
  arena.execute([&] {
    const SphereBvh bvh(testing::device(), scene, select(scene, {}));
    RenderSettings s = small_settings(64, 64);
    s.edges.enabled = true;
    const CameraParams camera = looking({0, 0, 10}, {0, 0, 0});
    Renderer renderer;
    std::atomic<bool> cancel{true};
    RenderStop by_flag;
    by_flag.cancel = &cancel;
    try {
      renderer.render(bvh, camera, s, by_flag);
      FAIL() << "a cancelled render returned a frame";
    } catch (const RenderStopped& e) {
      EXPECT_EQ(e.reason(), RenderStopped::Reason::cancelled);
    }
    // Edges of a stopped frame's depth: nothing, not half a frame's edges.
    const auto mask = renderer.edges(s.edges);
    EXPECT_EQ(std::count(mask.begin(), mask.end(), 0), static_cast<std::ptrdiff_t>(mask.size()));
    RenderStop late;
    late.deadline = std::chrono::steady_clock::now() - std::chrono::milliseconds(1);
    late.deadline_ms = 10000;
    try {
      renderer.render(bvh, camera, s, late);
      FAIL() << "a render past its deadline returned a frame";
    } catch (const RenderStopped& e) {
      EXPECT_EQ(e.reason(), RenderStopped::Reason::deadline);
      EXPECT_STREQ(e.what(), "frame exceeded the 10 s deadline");
    }
    cancel = false;
    const Frame after = renderer.render(bvh, camera, s, by_flag);
    Renderer fresh;
    const Frame expected = fresh.render(bvh, camera, s);
    EXPECT_EQ(after.rgb, expected.rgb);
    EXPECT_EQ(after.edges, expected.edges);
    EXPECT_GT(testing::hits(after), 100u);
  });
}

// A frame whose shading alone changed reuses the G-buffer of the last one (no primary ray) and
// is the frame a fresh renderer gives, bit for bit; a new camera, grid, seed or BVH object, or a
// stopped trace, traces again.
TEST(Renderer, AShadingChangeReusesTheTraceAndRendersTheSameFrame) {
  const std::vector<Ball> balls = random_balls(5, 400, 0.02, 0.05);
  const Scene scene = scene_of(balls);
  tbb::task_arena arena(2);
  arena.execute([&] {
    auto bvh = std::make_shared<const SphereBvh>(testing::device(), scene, select(scene, {}));
    const CameraParams camera = CameraParams::framing(scene.bounds(), 1.0);
    RenderSettings s = small_settings(96, 96);
    s.edges.enabled = true;
    s.keep_primitives = true;
    const auto same_as_fresh = [&](const Frame& f, const CameraParams& c, const RenderSettings& settings) {
      Renderer fresh;
      const Frame expected = fresh.render(*bvh, c, settings);
      EXPECT_EQ(f.rgb, expected.rgb);
      EXPECT_EQ(f.edges, expected.edges);
      EXPECT_EQ(f.particles, expected.particles);
      EXPECT_EQ(f.primitives, expected.primitives);
      EXPECT_EQ(std::memcmp(f.depth.data(), expected.depth.data(), f.depth.size() * sizeof(float)), 0);
    };
    Renderer renderer;
    const Frame first = renderer.render(bvh, camera, s);
    EXPECT_EQ(first.primary_rays, 96u * 96);
    s.shading.attribute = "value";
    s.shading.shadows = true;
    s.shading.ambient = 0.6f;
    const Frame reshaded = renderer.render(bvh, camera, s);
    EXPECT_EQ(reshaded.primary_rays, 0u);
    EXPECT_EQ(reshaded.timings.trace_ms, 0.0);
    EXPECT_NE(reshaded.rgb, first.rgb);
    EXPECT_GT(testing::hits(reshaded), 2000u);
    same_as_fresh(reshaded, camera, s);

    CameraParams moved = camera;
    moved.eye.x += 0.1;
    const Frame from_moved = renderer.render(bvh, moved, s);
    EXPECT_EQ(from_moved.primary_rays, 96u * 96);
    same_as_fresh(from_moved, moved, s);
    RenderSettings seeded = s;
    seeded.seed = 7;
    EXPECT_GT(renderer.render(bvh, moved, seeded).primary_rays, 0u);
    RenderSettings finer = seeded;
    finer.supersample = 2;
    EXPECT_GT(renderer.render(bvh, moved, finer).primary_rays, 0u);
    EXPECT_EQ(renderer.render(bvh, moved, finer).primary_rays, 0u);
    // The reference overload never reuses, and does not trust a trace it made.
    EXPECT_GT(renderer.render(*bvh, moved, finer).primary_rays, 0u);
    EXPECT_GT(renderer.render(bvh, moved, finer).primary_rays, 0u);

    // Another BVH object, even an equal one at a recycled address, is traced.
    const Scene fewer = scene_of({balls.begin(), balls.begin() + 100});
    bvh = std::make_shared<const SphereBvh>(testing::device(), fewer, select(fewer, {}));
    const Frame other = renderer.render(bvh, moved, finer);
    EXPECT_GT(other.primary_rays, 0u);
    same_as_fresh(other, moved, finer);

    // A stopped trace leaves nothing to reuse.
    std::atomic<bool> cancel{true};
    RenderStop stop;
    stop.cancel = &cancel;
    CameraParams third = moved;
    third.eye.y += 0.1;
    EXPECT_THROW(renderer.render(bvh, third, finer, stop), RenderStopped);
    cancel = false;
    const Frame after_stop = renderer.render(bvh, third, finer, stop);
    EXPECT_GT(after_stop.primary_rays, 0u);
    same_as_fresh(after_stop, third, finer);
  });
}

// A reused G-buffer keeps its shadow rays' answers under the same light (no shadow ray traced,
// the fresh renderer's frame bit for bit); a new light, shadows switched off and on again, a new
// trace or a stopped frame trace them again.
TEST(Renderer, AReshadeUnderTheSameLightTracesNoShadowRay) {
  const Scene scene = scene_of(random_balls(9, 300, 0.03, 0.06));
  tbb::task_arena arena(2);
  arena.execute([&] {
    const auto bvh = std::make_shared<const SphereBvh>(testing::device(), scene, select(scene, {}));
    const CameraParams camera = CameraParams::framing(scene.bounds(), 1.0);
    RenderSettings s = small_settings(80, 64);
    s.supersample = 2;
    s.shading.shadows = true;
    s.shading.attribute = "value";
    const auto expect_fresh = [&](const Frame& f, const RenderSettings& settings) {
      Renderer fresh;
      const Frame expected = fresh.render(*bvh, camera, settings);
      EXPECT_GT(expected.shadow_rays, 500u);
      EXPECT_EQ(f.rgb, expected.rgb);
      EXPECT_EQ(f.linear_rgb, expected.linear_rgb);
    };
    Renderer renderer;
    const Frame first = renderer.render(bvh, camera, s);
    EXPECT_GT(first.shadow_rays, 500u);
    s.shading.ambient = 0.5f;  // a live-AO refresh changes only what the ambient term reads
    const Frame again = renderer.render(bvh, camera, s);
    EXPECT_EQ(again.primary_rays, 0u);
    EXPECT_EQ(again.shadow_rays, 0u);
    EXPECT_NE(again.linear_rgb, first.linear_rgb);
    expect_fresh(again, s);

    s.shading.light_direction = Vec3d(0.2, 1, 0.3);
    const Frame relit = renderer.render(bvh, camera, s);
    EXPECT_EQ(relit.primary_rays, 0u);
    EXPECT_GT(relit.shadow_rays, 500u);
    expect_fresh(relit, s);
    EXPECT_EQ(renderer.render(bvh, camera, s).shadow_rays, 0u);

    RenderSettings unshadowed = s;
    unshadowed.shading.shadows = false;
    EXPECT_EQ(renderer.render(bvh, camera, unshadowed).shadow_rays, 0u);
    const Frame back_on = renderer.render(bvh, camera, s);
    EXPECT_GT(back_on.shadow_rays, 500u);
    expect_fresh(back_on, s);

    // A frame stopped in its shading leaves neither its trace nor its shadows to reuse.
    std::atomic<bool> cancel{true};
    RenderStop stop;
    stop.cancel = &cancel;
    EXPECT_THROW(renderer.render(bvh, camera, s, stop), RenderStopped);
    cancel = false;
    const Frame after_stop = renderer.render(bvh, camera, s, stop);
    EXPECT_GT(after_stop.primary_rays, 0u);
    EXPECT_GT(after_stop.shadow_rays, 500u);
    expect_fresh(after_stop, s);
  });
}

TEST(Renderer, OneAndTwoThreadsGiveTheSameImageBitForBit) {
  const Scene scene = scene_of(random_balls(11, 3000, 0.005, 0.03));
  RenderSettings s = small_settings(190, 130);
  s.supersample = 2;
  s.shading.attribute = "value";
  s.shading.shadows = true;
  s.shading.phong = true;
  s.edges.enabled = true;
  s.edges.graded = true;
  const CameraParams camera = CameraParams::framing(scene.bounds(), 190.0 / 130.0);
  const Frame one = render_on(1, scene, camera, s), two = render_on(2, scene, camera, s);
  EXPECT_EQ(one.rgb, two.rgb);
  EXPECT_EQ(std::memcmp(one.depth.data(), two.depth.data(), one.depth.size() * sizeof(float)), 0);
  EXPECT_EQ(one.edges, two.edges);
  EXPECT_EQ(one.particles, two.particles);
  EXPECT_GT(testing::hits(one), 1000u);
}

TEST(Renderer, ReducedResolutionAndSupersamplingSizes) {
  const Scene scene = scene_of({{0, 0, 0, 1.0}});
  RenderSettings s = small_settings(128, 96);
  s.reduce = 4;
  const Frame reduced = render_on(1, scene, looking({0, 0, 5}, {0, 0, 0}), s);
  EXPECT_EQ(reduced.width, 32);
  EXPECT_EQ(reduced.height, 24);
  EXPECT_EQ(reduced.rgb.size(), 32u * 24 * 3);
  EXPECT_EQ(reduced.primary_rays, 32u * 24);
  s.reduce = 1;
  s.supersample = 3;
  const Frame still = render_on(1, scene, looking({0, 0, 5}, {0, 0, 0}), s);
  EXPECT_EQ(still.width, 128);
  EXPECT_EQ(still.primary_rays, 128u * 96 * 9);
  // Anti-aliased silhouette: some pixels are strictly between background and sphere colour.
  int mixed = 0;
  for (std::size_t p = 0; p < still.depth.size(); ++p) {
    const float g = still.linear_rgb[3 * p + 1];
    mixed += std::isfinite(still.depth[p]) && g > 0.9f && g < 0.999f;
  }
  EXPECT_GT(mixed, 20);
}

TEST(Renderer, BadSettingsAreErrors) {
  const Scene scene = scene_of({{0, 0, 0, 1.0}});
  RenderSettings s = small_settings(0, 10);
  EXPECT_THROW(render_on(1, scene, looking({0, 0, 5}, {0, 0, 0}), s), InputError);
  s = small_settings(10, 10);
  s.reduce = 3;
  EXPECT_THROW(render_on(1, scene, looking({0, 0, 5}, {0, 0, 0}), s), InputError);
  s = small_settings(10, 10);
  s.shading.attribute = "nope";
  EXPECT_THROW(render_on(1, scene, looking({0, 0, 5}, {0, 0, 0}), s), InputError);
}

}  // namespace
}  // namespace vicinity
