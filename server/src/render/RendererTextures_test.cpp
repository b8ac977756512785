// Vicinity shading at render time: the ambient term is the baked texture, looked up at the hit
// point's uv, bilinearly, wrapped in u and clamped in v.
#include <gtest/gtest.h>

#include "bake/Baker.h"
#include "render/RenderTesting.h"

namespace vicinity {
namespace {

using testing::render_on;
using testing::scene_of;
using testing::small_settings;

TextureSet constant_textures(std::size_t particles, float value) {
  std::vector<float> ao(particles * 256, value);
  TextureSet::Builder b(16, particles, 1.f, 1.f, -1);  // quantised by ao_max = 1, no gamma
  b.add_rows(ao);
  return std::move(b).finish();
}

CameraParams head_on() {
  CameraParams c;
  c.eye = {0, 0, 5};
  c.look_at = {0, 0, 0};
  c.up = {0, 1, 0};
  return c;
}

TEST(RendererTextures, AmbientIsScaledByTheBakedValue) {
  const Scene scene = scene_of({{0, 0, 0, 1.0}});
  RenderSettings s = small_settings(41, 41);
  s.shading.ambient = 1.f;
  s.shading.diffuse = 0.f;  // the pixel is exactly base x ambient x texture
  const Frame plain = render_on(1, scene, head_on(), s);
  const TextureSet half = constant_textures(1, 0.5f);
  s.shading.textures = &half;
  const Frame shaded = render_on(1, scene, head_on(), s);
  const std::size_t centre = 20 * 41 + 20;
  ASSERT_NE(shaded.particles[centre], kNoParticle);
  EXPECT_NEAR(shaded.linear_rgb[3 * centre + 1], plain.linear_rgb[3 * centre + 1] * (128.f / 255.f), 1e-5f);
}

// Bake a sphere with an occluder above it, render both from the side: the baked sphere's top
// (facing the occluder) is darker than its equator, and by the baked amount.
TEST(RendererTextures, BakedOcclusionDarkensWhereTheBakeSaysSo) {
  const Scene scene = scene_of({{0, 0, 0, 1.0}, {0, 0, 2.2, 1.0}});
  Frame frame;
  float texel_top = 0, texel_side = 0;
  tbb::task_arena arena(2);
  arena.execute([&] {
    const SphereBvh bvh(testing::device(), scene, select(scene, {}));
    BakeSettings bake_settings;
    bake_settings.samples = 64;
    BakeProgress progress;
    std::vector<float> ao;
    const BakeResult result = bake(bvh, bake_settings, progress, [&](std::uint64_t, std::size_t, std::span<const float> rows, std::span<const std::uint8_t>, std::span<const float>) {
      ao.insert(ao.end(), rows.begin(), rows.end());
    });
    TextureSet::Builder builder(16, 2, 1.f, result.ao_max, -1);
    builder.add_rows(ao);
    const TextureSet textures = std::move(builder).finish();
    texel_top = textures.lookup(0, 0.25f, 0.5f / 16);  // near +z
    texel_side = textures.lookup(0, 0.75f, 0.5f);      // equator, facing -y (the camera)
    RenderSettings s = small_settings(81, 81);
    s.shading.ambient = 1.f;
    s.shading.diffuse = 0.f;
    s.shading.textures = &textures;
    CameraParams side;
    side.eye = {0, -8, 0};
    side.look_at = {0, 0, 0};
    side.up = {0, 0, 1};
    Renderer renderer;
    frame = renderer.render(bvh, side, s);
  });
  EXPECT_LT(texel_top, 0.85f * texel_side);
  // The pixel showing the sphere's equator facing the camera vs one near its top.
  const float equator = frame.linear_rgb[3 * (40 * 81 + 40) + 1];
  int top_row = 40;
  while (top_row > 0 && frame.particles[static_cast<std::size_t>(top_row - 1) * 81 + 40] == 0) --top_row;
  const float near_top = frame.linear_rgb[3 * (static_cast<std::size_t>(top_row + 2) * 81 + 40) + 1];
  EXPECT_LT(near_top, 0.9f * equator);
}

TEST(RendererTextures, TexturesForAnotherCropAreRefused) {
  const Scene scene = scene_of({{0, 0, 0, 1.0}, {3, 0, 0, 1.0}});
  const TextureSet one = constant_textures(1, 1.f);
  RenderSettings s = small_settings(16, 16);
  s.shading.textures = &one;
  EXPECT_THROW(render_on(1, scene, head_on(), s), InputError);
}

// Baked direct light on an isolated sphere against render-time Lambert. Ambient 0, diffuse 1, so a
// pixel is base x (direct term). The bound on |lookup_light - max(0, n.l)| where the bilinear
// footprint stays on the lit side (n.l > 0.65: 1.5 texels, at most 0.59 rad, from the point):
//   bake: five sigma of the 7x7 jittered mean, 0.0301 (bake/BakedLight_test.cpp);
//   texel means vs the point value: bilinear interpolation of f(u, v) = n.l from texel centres
//   errs by at most h^2/8 (|f_uu| + |f_vv|), and a texel mean differs from its centre value by
//   at most h^2/24 (|f_uu| + |f_vv|), with |f_uu| <= (2 pi)^2, |f_vv| <= pi^2, h = 1/16: 0.0321;
//   8-bit quantisation by the light's maximum (<= 1): half a step, 0.0020.
// The light is kept 11 degrees or more off the poles' parallels, where v is clamped.
TEST(RendererTextures, BakedLightMatchesRenderTimeLambertOnTheLitSide) {
  const Scene scene = scene_of({{0, 0, 0, 1.0}});
  const Vec3d l = normalize(Vec3d{0.3, -1, 0.2});
  TextureSet textures;
  tbb::task_arena arena(2);
  arena.execute([&] {
    const SphereBvh bvh(testing::device(), scene, select(scene, {}));
    BakeSettings bake_settings;
    bake_settings.light = BakedLight{l, 1.f};
    BakeProgress progress;
    std::vector<float> ao, light;
    const BakeResult result = bake(bvh, bake_settings, progress,
                                   [&](std::uint64_t, std::size_t, std::span<const float> rows, std::span<const std::uint8_t>,
                                       std::span<const float> light_rows) {
                                     ao.insert(ao.end(), rows.begin(), rows.end());
                                     light.insert(light.end(), light_rows.begin(), light_rows.end());
                                   });
    TextureSet::Builder builder(16, 1, 2.f, result.ao_max, 1);
    builder.enable_light(result.light_max);
    builder.add_rows(ao, light);
    textures = std::move(builder).finish();
  });
  RenderSettings s = small_settings(101, 101);
  s.shading.ambient = 0.f;
  s.shading.diffuse = 1.f;
  s.shading.light_direction = l;
  s.shading.shadows = true;
  s.shading.textures = &textures;
  const CameraParams side = testing::looking({0, -6, 0}, {0, 0, 0}, 30, {0, 0, 1});
  const Frame lambert = render_on(2, scene, side, s);
  s.shading.baked_light = true;
  const Frame baked = render_on(2, scene, side, s);
  EXPECT_GT(lambert.shadow_rays, 0u);
  EXPECT_EQ(baked.shadow_rays, 0u);  // no shadow ray is traced for baked light
  const float base = srgb_to_linear(s.shading.particle_srgb.y);
  const float tolerance = base * (0.0301f + 0.0321f + 0.0020f + 1e-4f);
  int compared = 0;
  float worst = 0;
  for (std::size_t p = 0; p < lambert.particles.size(); ++p) {
    if (lambert.particles[p] == kNoParticle) continue;
    const float reference = lambert.linear_rgb[3 * p + 1];
    if (reference <= 0.65f * base) continue;
    EXPECT_NEAR(baked.linear_rgb[3 * p + 1], reference, tolerance) << "pixel " << p;
    worst = std::max(worst, std::abs(baked.linear_rgb[3 * p + 1] - reference));
    ++compared;
  }
  EXPECT_GT(compared, 1000);
  std::printf("baked light vs Lambert: %d pixels, worst %.5f (tolerance %.5f)\n", compared, static_cast<double>(worst),
              static_cast<double>(tolerance));
  // The unlit side stays dark with baked light, as with Lambert.
  const std::size_t far_side = 50 * 101 + 15;  // left of centre: facing -x, away from the light's +x
  if (baked.particles[far_side] != kNoParticle) {
    EXPECT_LT(baked.linear_rgb[3 * far_side + 1], lambert.linear_rgb[3 * far_side + 1] + tolerance);
  }
}

TEST(RendererTextures, BakedLightNeedsALightChannel) {
  const Scene scene = scene_of({{0, 0, 0, 1.0}});
  const TextureSet no_light = constant_textures(1, 1.f);
  RenderSettings s = small_settings(16, 16);
  s.shading.baked_light = true;
  EXPECT_THROW(render_on(1, scene, head_on(), s), InputError);  // no textures at all
  s.shading.textures = &no_light;
  try {
    render_on(1, scene, head_on(), s);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("light channel"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vicinity
