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
    const BakeResult result = bake(bvh, bake_settings, progress, [&](std::uint64_t, std::size_t, std::span<const float> rows, std::span<const std::uint8_t>) {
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

}  // namespace
}  // namespace vicinity
