// The stiff cases: every one must give a correct image (checked against geometry or a reference
// render), never NaN, holes or acne.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "math/Rng.h"
#include "render/RenderTesting.h"

namespace vicinity {
namespace {

using testing::all_finite;
using testing::Ball;
using testing::hits;
using testing::render_on;
using testing::scene_of;
using testing::looking;
using testing::small_settings;


// Pixels of an on-axis sphere inside / outside its analytic disc (one-pixel ring excepted).
void expect_disc(const Frame& f, double disc_px) {
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      const double rho = std::hypot(x + 0.5 - 0.5 * f.width, y + 0.5 - 0.5 * f.height);
      const bool hit = f.particles[static_cast<std::size_t>(y) * f.width + x] != kNoParticle;
      if (rho < disc_px - 1.0) {
        ASSERT_TRUE(hit) << "hole at " << x << "," << y;
      }
      if (rho > disc_px + 1.0) {
        ASSERT_FALSE(hit) << "spill at " << x << "," << y;
      }
    }
}

double disc_pixels(double r, double d, double fov_deg, int height) {
  return 0.5 * height / std::tan(0.5 * fov_deg * std::numbers::pi / 180) * std::tan(std::asin(r / d));
}

TEST(RendererRobustness, FarCameraTenThousandSceneSizesAway) {
  const double d = 2e4;  // the scene (a unit sphere plus a neighbour) is 2 units across
  const double fov = 2.0 * std::atan(1.5 / d) * 180 / std::numbers::pi;
  const Scene scene = scene_of({{0, 0, 0, 1.0}, {0, 0, -1.5, 0.5}});
  const Frame f = render_on(2, scene, looking({0, 0, d}, {0, 0, 0}, fov), small_settings(120, 120));
  ASSERT_TRUE(all_finite(f));
  expect_disc(f, disc_pixels(1.0, d, fov, 120));
  EXPECT_NEAR(f.depth[60 * 120 + 60], d - 1.0, 1e-6 * d);
  // Smooth shading: along a row through the centre, brightness changes gradually (no acne).
  for (int x = 25; x < 95; ++x)  // the disc spans x = 20..100
    EXPECT_LT(std::abs(f.linear_rgb[3 * (60 * 120 + x) + 1] - f.linear_rgb[3 * (60 * 120 + x + 1) + 1]), 0.05f) << x;
}

// Positions are float32 relative to the scene's origin, so a sphere 0.75 away from it is stored
// to within 6e-8: 6% of a 1e-6 radius. The image must be exact for the sphere as stored.
TEST(RendererRobustness, TinyRadiiOfAMillionthOfTheScene) {
  const double r = 1e-6;
  const Scene scene = scene_of({{0, 0, 0, r}, {1, 1, 1, 0.5}});  // the scene is about 2 units across
  const Vec3d stored = scene.position(0);
  const double d = 20 * r;
  const Frame f = render_on(2, scene, looking(stored + Vec3d(0, 0, d), stored, 30), small_settings(101, 101));
  ASSERT_TRUE(all_finite(f));
  expect_disc(f, disc_pixels(r, d, 30, 101));
  EXPECT_NEAR(f.depth[50 * 101 + 50], d - r, 1e-5 * (d - r));  // the centre pixel's ray is the axis
}

TEST(RendererRobustness, RadiiFromTenThousandthToOneInOneScene) {
  std::vector<Ball> balls;
  Rng rng(5, 0);
  for (int i = 0; i < 4000; ++i)
    balls.push_back({10 * rng.uniform_double(), 10 * rng.uniform_double(), 10 * rng.uniform_double(),
                     std::pow(10.0, -4.0 + 4.0 * rng.uniform_double()), rng.uniform_float()});
  const Scene scene = scene_of(balls);
  RenderSettings s = small_settings(160, 120);
  s.shading.shadows = true;
  s.edges.enabled = true;
  const CameraParams camera = CameraParams::framing(scene.bounds(), 160.0 / 120.0);
  const Frame one = render_on(1, scene, camera, s), two = render_on(2, scene, camera, s);
  ASSERT_TRUE(all_finite(one));
  EXPECT_GT(hits(one), 500u);
  EXPECT_EQ(one.rgb, two.rgb);
}

TEST(RendererRobustness, GrazingRaysAtSilhouettesStayFinite) {
  // Rows of touching spheres seen edge-on: most primary rays graze some sphere.
  std::vector<Ball> row;
  for (int i = 0; i < 40; ++i) row.push_back({2.0 * i, 0, 0, 1.0});
  const Scene scene = scene_of(row);
  RenderSettings s = small_settings(200, 50);
  s.shading.shadows = true;
  s.shading.phong = true;
  s.shading.light_direction = Vec3d(1, 0, 1e-7);  // light grazing along the row
  const Frame f = render_on(2, scene, looking({-10, 1.0 - 1e-7, 0}, {80, 1.0 - 1e-7, 0}, 10, {0, 0, 1}), s);
  ASSERT_TRUE(all_finite(f));
  EXPECT_GT(hits(f), 100u);
}

TEST(RendererRobustness, CameraInsideASphereSeesItsInnerWall) {
  const Scene scene = scene_of({{0, 0, 0, 1.0}, {5, 0, 0, 1.0}, {0, 0, -0.2, 0.1}});
  RenderSettings s = small_settings(64, 48);
  s.shading.shadows = true;
  const Frame f = render_on(2, scene, looking({0, 0, 0.5}, {0, 0, -1}, 60), s);
  ASSERT_TRUE(all_finite(f));
  int wall = 0;
  for (std::size_t p = 0; p < f.depth.size(); ++p) {
    ASSERT_NE(f.particles[p], kNoParticle) << p;  // every ray ends on the wall (or the small sphere)
    if (f.particles[p] == 0) {
      ++wall;
      ASSERT_LE(f.depth[p], 1.5f + 1e-5f);  // no point of the wall is farther than 1 + 0.5
      ASSERT_GE(f.depth[p], 0.5f - 1e-5f);
    }
  }
  EXPECT_GT(wall, 1000);
}

TEST(RendererRobustness, CoincidentAndNestedSpheresLookLikeOne) {
  const CameraParams camera = looking({0, 0, 6}, {0, 0, 0});
  RenderSettings s = small_settings(80, 80);
  s.shading.shadows = true;
  s.edges.enabled = true;
  const Frame single = render_on(2, scene_of({{0, 0, 0, 1.0, 0.5f}}), camera, s);
  const Frame coincident = render_on(2, scene_of({{0, 0, 0, 1.0, 0.5f}, {0, 0, 0, 1.0, 0.5f}}), camera, s);
  const Frame nested = render_on(2, scene_of({{0, 0, 0, 1.0, 0.5f}, {0.1, 0, 0, 0.5, 0.5f}}), camera, s);
  ASSERT_TRUE(all_finite(coincident) && all_finite(nested));
  EXPECT_EQ(single.rgb, coincident.rgb);
  EXPECT_EQ(single.rgb, nested.rgb);
  EXPECT_EQ(single.depth, nested.depth);
  EXPECT_EQ(single.edges, coincident.edges);
}

// A wrong radius buries most spheres in others; renders from outside trace only the surface
// (trace/HiddenSpheres.h), and must show exactly what tracing every sphere shows: from afar
// (re-based rays), from near, orthographic, and from inside the blob (the whole scene again).
TEST(RendererRobustness, SpheresBuriedInOthersLeftOutRenderTheSamePixels) {
  Rng rng(11, 0);
  std::vector<Ball> balls;
  for (int i = 0; i < 1500; ++i)
    balls.push_back({rng.uniform_double(), rng.uniform_double(), rng.uniform_double(), 0.3, rng.uniform_float()});
  const Scene scene = scene_of(balls);
  {
    const SphereBvh bvh(testing::device(), scene, select(scene, {}), HiddenSurfaces::kLeaveOut);
    ASSERT_TRUE(bvh.has_surface_scene());
    EXPECT_GT(bvh.stats().hidden, balls.size() / 2);
  }
  RenderSettings s = small_settings(96, 72);
  s.shading.attribute = "value";
  s.shading.shadows = true;
  s.edges.enabled = true;
  CameraParams ortho = looking({0.5, 0.5, 4}, {0.5, 0.5, 0.5});
  ortho.ortho_height = 2.5;
  const CameraParams cameras[] = {looking({40, 30, 50}, {0.5, 0.5, 0.5}, 3), looking({2.5, 1.5, 2}, {0.5, 0.5, 0.5}, 50),
                                  ortho, looking({0.5, 0.5, 0.5}, {1, 0, 0}, 70)};
  for (const CameraParams& camera : cameras) {
    const Frame all = render_on(2, scene, camera, s);
    const Frame surface = render_on(2, scene, camera, s, {}, HiddenSurfaces::kLeaveOut);
    ASSERT_TRUE(all_finite(surface));
    EXPECT_GT(hits(surface), 1000u);
    EXPECT_EQ(all.particles, surface.particles) << "camera at " << camera.eye.x << "," << camera.eye.y << "," << camera.eye.z;
    EXPECT_EQ(all.depth, surface.depth);
    EXPECT_EQ(all.rgb, surface.rgb);
    EXPECT_EQ(all.edges, surface.edges);
  }
}

TEST(RendererRobustness, AllNanAndConstantAttributes) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  RenderSettings s = small_settings(40, 40);
  s.shading.attribute = "value";
  const CameraParams camera = looking({0, 0, 5}, {0, 0, 0});
  const Frame all_nan = render_on(1, scene_of({{-0.5, 0, 0, 0.5, nan}, {0.5, 0, 0, 0.5, nan}}), camera, s);
  const Frame constant = render_on(1, scene_of({{-0.5, 0, 0, 0.5, 3.f}, {0.5, 0, 0, 0.5, 3.f}}), camera, s);
  ASSERT_TRUE(all_finite(all_nan) && all_finite(constant));
  // Head-on centre pixel of a sphere: n.l depends only on the light, so the colour is the base
  // colour times a known factor; compare the hue with the expected map entry.
  const std::size_t centre = 20 * 40 + 10;
  ASSERT_NE(all_nan.particles[centre], kNoParticle);
  const Vec3f nan_linear{srgb_to_linear(1.f), srgb_to_linear(0.f), srgb_to_linear(1.f)};  // magenta
  EXPECT_NEAR(all_nan.linear_rgb[3 * centre + 1], 0.f, 1e-6f);
  EXPECT_GT(all_nan.linear_rgb[3 * centre + 0], 0.1f * nan_linear.x);
  const Vec3f mid = [] {
    ColorMapping m;
    m.lo = m.hi = 3.f;
    return ColorLut(m).lookup(3.f);
  }();
  const float ratio_r = constant.linear_rgb[3 * centre] / mid.x, ratio_b = constant.linear_rgb[3 * centre + 2] / mid.z;
  EXPECT_NEAR(ratio_r, ratio_b, 1e-3f);  // the same shading factor on every channel: the map's middle colour
}

TEST(RendererRobustness, SceneAMillionAwayRendersLikeTheSceneAtTheOrigin) {
  std::vector<Ball> balls;
  Rng rng(8, 0);
  for (int i = 0; i < 500; ++i)
    balls.push_back({rng.uniform_double(), rng.uniform_double(), rng.uniform_double(), 0.02 + 0.03 * rng.uniform_double(),
                     rng.uniform_float()});
  const Vec3d offset{1e6, 1e6, 1e6};
  const Scene near = scene_of(balls), far = scene_of(balls, offset);
  RenderSettings s = small_settings(120, 90);
  s.shading.attribute = "value";
  s.shading.shadows = true;
  CameraParams camera = CameraParams::framing(near.bounds(), 120.0 / 90.0);
  const Frame a = render_on(2, near, camera, s);
  camera.eye += offset;
  camera.look_at += offset;
  const Frame b = render_on(2, far, camera, s);
  ASSERT_TRUE(all_finite(b));
  int differing = 0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i) {
    EXPECT_LE(std::abs(int(a.rgb[i]) - int(b.rgb[i])), 1) << "channel " << i;
    differing += a.rgb[i] != b.rgb[i];
  }
  EXPECT_LT(differing, static_cast<int>(a.rgb.size() / 100));
}

TEST(RendererRobustness, NoShadowAcneOnALitSphere) {
  // With the light from the camera, a lone sphere has no shadow anywhere it is visible.
  const Scene scene = scene_of({{0, 0, 0, 1e-3}});  // small radius: offsets must still be relative
  const CameraParams camera = looking({0, 0, 5e-3}, {0, 0, 0});
  RenderSettings s = small_settings(96, 96);
  s.shading.light_direction = Vec3d(0.2, 0.3, 1);
  const Frame without = render_on(2, scene, camera, s);
  s.shading.shadows = true;
  const Frame with = render_on(2, scene, camera, s);
  EXPECT_EQ(without.rgb, with.rgb);
  EXPECT_GT(with.shadow_rays, 1000u);
}

}  // namespace
}  // namespace vicinity
