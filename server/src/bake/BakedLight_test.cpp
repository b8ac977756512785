// Baked direct light: the analytic Lambert mean on an isolated sphere, shadows cast by a second
// sphere exactly where the geometric shadow test says, the AO left bit-identical, determinism,
// and the file round trip.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "bake/BakeTesting.h"
#include "bake/Baker.h"
#include "bake/Dilation.h"
#include "scene/Generators.h"
#include "scene/SceneBuilder.h"
#include "textures/TextureFile.h"
#include "textures/UvMapping.h"

namespace vicinity {
namespace {

using testing::bake_all;
using testing::Baked;
Scene scene_of(const std::vector<std::array<double, 4>>& balls) { return testing::spheres(balls); }

BakeSettings with_light(Vec3d direction, int samples = 49) {
  BakeSettings s;
  s.samples = samples;
  s.light = BakedLight{direction, 1.f};
  return s;
}

// The mean of max(0, n.l) over texel (i, j)'s (u, v) square, which is what its samples are drawn
// uniformly from, by the midpoint rule on a g x g grid (error O(1/g^2), far below the tolerance).
double analytic_lambert(int i, int j, int res, const Vec3d& l, int g = 64) {
  double sum = 0;
  for (int b = 0; b < g; ++b)
    for (int a = 0; a < g; ++a) sum += std::max(0.0, dot(direction_of_uv((i + (a + 0.5) / g) / res, (j + (b + 0.5) / g) / res), l));
  return sum / (g * g);
}

// The tolerance S jittered samples give a texel's mean of f = max(0, n.l): on an s x s pattern
// (s^2 = S) each sample is uniform in a stratum of side h / s (h = 1 / res) in u and v, where f
// varies by at most R = (|df/du| + |df/dv|) h / s <= (2 pi + pi) h / s; a variable in a range R
// has standard deviation <= R / 2 (Popoviciu), so the mean of S independent strata has
// sigma <= R / (2 sqrt(S)). Five sigma, plus 1e-5 for float rounding of the origins.
double lambert_tolerance(int samples, int res) {
  const double s = std::sqrt(static_cast<double>(samples));
  const double range = 3 * std::numbers::pi / res / s;
  return 5 * range / (2 * s) + 1e-5;
}

TEST(BakedLight, IsolatedSphereBakesTheAnalyticLambertMean) {
  for (const Vec3d l : {Vec3d{0, 0, 1}, normalize(Vec3d{0.3, -0.5, 0.8})}) {
    const Baked b = bake_all(scene_of({{0, 0, 0, 1}}), with_light(l));
    ASSERT_EQ(b.light.size(), 256u);
    const double tolerance = lambert_tolerance(49, 16);  // 0.0301
    double worst = 0;
    for (int j = 0; j < 16; ++j)
      for (int i = 0; i < 16; ++i) {
        const double expected = analytic_lambert(i, j, 16, l);
        EXPECT_NEAR(b.light[static_cast<std::size_t>(j * 16 + i)], expected, tolerance) << "texel " << i << "," << j;
        worst = std::max(worst, std::abs(b.light[static_cast<std::size_t>(j * 16 + i)] - expected));
      }
    // Facing-away samples trace nothing: about half the samples of the sphere face the light.
    EXPECT_GT(b.result.light_rays, 256u * 49 * 4 / 10);
    EXPECT_LT(b.result.light_rays, 256u * 49 * 6 / 10);
    EXPECT_EQ(b.result.light_culled_rays, 0u);  // no neighbours
    EXPECT_GT(b.result.light_max, 0.9f);
    std::printf("light along (%.2f, %.2f, %.2f): worst texel error %.5f (tolerance %.5f)\n", l.x, l.y, l.z, worst, tolerance);
  }
  // +z: the top row is near 1, the bottom row (facing away) exactly 0.
  const Baked b = bake_all(scene_of({{0, 0, 0, 1}}), with_light({0, 0, 5}));
  for (int i = 0; i < 16; ++i) EXPECT_EQ(b.light[static_cast<std::size_t>(15 * 16 + i)], 0.f);
  // Intensity scales the value.
  BakeSettings twice = with_light({0, 0, 1});
  twice.light->intensity = 2.f;
  const Baked b2 = bake_all(scene_of({{0, 0, 0, 1}}), twice);
  for (std::size_t k = 0; k < 256; ++k) EXPECT_FLOAT_EQ(b2.light[k], 2.f * b.light[k]);
}

// Whether the ray from `p` towards `l` meets the sphere (c, r).
bool shadowed(const Vec3d& p, const Vec3d& l, const Vec3d& c, double r) {
  const Vec3d f = p - c;
  const double b = dot(f, l);
  const Vec3d perp = f - l * b;
  return b < 0 && dot(perp, perp) < r * r;
}

TEST(BakedLight, SecondSphereShadowsExactlyWhereTheGeometricTestSays) {
  // The far sphere at the origin, a smaller near one 3 radii away along the (tilted) light.
  const Vec3d l = normalize(Vec3d{1, 0.5, 2});
  const Vec3d near_centre = l * 3.0;
  const double near_radius = 0.6;
  for (const bool culling : {true, false}) {
    BakeSettings s = with_light(l);
    s.neighbour_culling = culling;
    s.neighbour_reach = 3.f;  // so that the near sphere is a culling neighbour
    const Baked b = bake_all(scene_of({{0, 0, 0, 1}, {near_centre.x, near_centre.y, near_centre.z, near_radius}}), s);
    int in_shadow = 0, lit = 0;
    for (int j = 0; j < 16; ++j)
      for (int i = 0; i < 16; ++i) {
        // The test at the texel centre decides; only texels the test gives one answer across
        // (a 17 x 17 grid over the texel, edges included) are away from the shadow boundary.
        const Vec3d centre = direction_of_uv((i + 0.5) / 16, (j + 0.5) / 16);
        const bool dark = shadowed(centre, l, near_centre, near_radius);
        bool uniform = true;
        for (int b2 = 0; b2 <= 16 && uniform; ++b2)
          for (int a = 0; a <= 16 && uniform; ++a) {
            const Vec3d p = direction_of_uv((i + a / 16.0) / 16, (j + b2 / 16.0) / 16);
            uniform = shadowed(p, l, near_centre, near_radius) == dark;
          }
        if (!uniform) continue;
        const float value = b.light[static_cast<std::size_t>(j * 16 + i)];
        if (dark) {
          EXPECT_EQ(value, 0.f) << "texel " << i << "," << j << " should be in shadow";
          ++in_shadow;
        } else {
          EXPECT_NEAR(value, analytic_lambert(i, j, 16, l), lambert_tolerance(49, 16)) << "texel " << i << "," << j << " should be lit";
          ++lit;
        }
      }
    EXPECT_GE(in_shadow, 4);  // the test has something to check on both sides
    EXPECT_GE(lit, 60);
    // The near sphere (particle 1) is lit where it faces the light: its brightest texel is near 1.
    EXPECT_GT(*std::max_element(b.light.begin() + 256, b.light.end()), 0.9f);
    if (culling) {
      EXPECT_GT(b.result.light_culled_rays, 0u);
    }
  }
}

// A small dense cluster: neighbours, inside texels, culling.
Scene cluster() {
  std::vector<std::array<double, 4>> balls;
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 3; ++x) balls.push_back({x * 1.7, y * 1.8 + 0.1 * x, z * 1.75, 1.0});
  return scene_of(balls);
}

TEST(BakedLight, AmbientOcclusionIsBitIdenticalWithAndWithoutLight) {
  const Scene scene = cluster();
  for (const int variant : {0, 1, 2, 3}) {
    BakeSettings plain;
    plain.samples = 25;
    if (variant == 1) plain.adaptive_tolerance = 0.05f;
    if (variant == 2) plain.hidden_probe = 2;
    if (variant == 3) plain.inside_test = InsideTest::back_faces;
    BakeSettings lit = plain;
    lit.light = BakedLight{{0.2, -0.4, 1}, 0.8f};
    const Baked a = bake_all(scene, plain), b = bake_all(scene, lit);
    EXPECT_TRUE(a.light.empty());
    EXPECT_EQ(b.light.size(), b.ao.size());
    EXPECT_EQ(a.ao, b.ao) << "variant " << variant;  // bit for bit
    EXPECT_EQ(a.inside, b.inside);
    EXPECT_EQ(a.result.rays, b.result.rays);
    EXPECT_EQ(a.result.culled_rays, b.result.culled_rays);
    EXPECT_EQ(a.result.light_rays, 0u);
    EXPECT_GT(b.result.light_rays, 0u);
    for (float v : b.light) EXPECT_TRUE(std::isfinite(v) && v >= 0.f && v <= 0.8f);
  }
}

TEST(BakedLight, InsideTexelsAreDilatedAndThreadsDoNotMatter) {
  const Scene scene = cluster();
  BakeSettings s = with_light({0.2, -0.4, 1}, 16);
  const Baked one = bake_all(scene, s, 1), two = bake_all(scene, s, 2);
  EXPECT_EQ(one.light, two.light);
  EXPECT_EQ(one.ao, two.ao);
  EXPECT_GT(one.result.inside_texels, 0u);
  // Verify mode: the neighbour test never disagrees with Embree on the light rays either.
  BakeSettings verify = s;
  verify.verify_culling = true;
  const Baked v = bake_all(scene, verify);
  EXPECT_EQ(v.light, one.light);
  EXPECT_EQ(v.result.culling_disagreements, 0u);
  // Inside texels are dilated exactly as the AO is: zero them and dilate again, nothing changes.
  ASSERT_GT(one.result.inside_texels, 0u);
  std::vector<float> redone = one.light;
  DilationScratch scratch;
  for (std::size_t p = 0; p < redone.size() / 256; ++p) {
    const std::span<float> row(redone.data() + p * 256, 256);
    const std::span<const std::uint8_t> flags(one.inside.data() + p * 256, 256);
    for (std::size_t t = 0; t < 256; ++t)
      if (flags[t]) row[t] = 0.f;
    dilate_inside(16, row, flags, scratch);
  }
  EXPECT_EQ(redone, one.light);
  std::size_t lit_inside = 0;
  for (std::size_t k = 0; k < one.light.size(); ++k) lit_inside += one.inside[k] && one.light[k] > 0.f;
  EXPECT_GT(lit_inside, 0u);  // not left dark
}

TEST(BakedLight, HiddenParticlesGetNoLight) {
  GeneratorParams p;
  p.count = 1500;
  const Scene ball = generate(GeneratorKind::Fireball, p);  // a closed ball: its inner particles are hidden
  BakeSettings s = with_light({0.2, 0.1, 1}, 9);
  s.resolution = 8;
  const Baked full = bake_all(ball, s);
  s.hidden_probe = 4;
  const Baked probed = bake_all(ball, s);
  ASSERT_GT(probed.result.hidden_particles, 10u);
  ASSERT_EQ(probed.light.size(), full.light.size());
  // Every particle is either as in the full bake (AO and light), or left out: AO and light all 0.
  std::size_t left_out = 0;
  for (std::size_t k = 0; k < ball.size(); ++k) {
    const auto row = [&](const std::vector<float>& v) { return std::vector<float>(v.begin() + static_cast<std::ptrdiff_t>(k * 64), v.begin() + static_cast<std::ptrdiff_t>(k * 64 + 64)); };
    if (row(probed.ao) == row(full.ao) && row(probed.light) == row(full.light)) continue;
    ++left_out;
    EXPECT_EQ(row(probed.ao), std::vector<float>(64, 0.f)) << "particle " << k;
    EXPECT_EQ(row(probed.light), std::vector<float>(64, 0.f)) << "particle " << k;
  }
  EXPECT_GT(left_out, 0u);
  EXPECT_LE(left_out, probed.result.hidden_particles);
}

TEST(BakedLight, InvalidLightSettingsNameTheField) {
  BakeSettings s;
  s.light = BakedLight{{0, 0, 0}, 1.f};
  EXPECT_NE(s.validate().find("light direction"), std::string::npos);
  s.light = BakedLight{{0, std::nan(""), 1}, 1.f};
  EXPECT_NE(s.validate().find("light direction"), std::string::npos);
  s.light = BakedLight{{0, 0, 1}, -1.f};
  EXPECT_NE(s.validate().find("light intensity"), std::string::npos);
  s.light = BakedLight{{0, 0, 1}, INFINITY};
  EXPECT_NE(s.validate().find("light intensity"), std::string::npos);
  s.light = BakedLight{{0, 0, 1}, 0.f};
  EXPECT_EQ(s.validate(), "");
}

TEST(BakedLight, TextureFileRoundTripOfTheLightChannelIsExactToHalfPrecision) {
  const Baked b = bake_all(cluster(), with_light({0.2, -0.4, 1}, 9));
  char dir[] = "/tmp/vicinity-light-XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  const std::string path = std::string(dir) + "/t.exr";
  TextureFileInfo info;
  info.particles = b.ao.size() / 256;
  info.samples = 9;
  info.light = TextureFileInfo::Light{{0.2f, -0.4f, 1.f}, 1.f, 0.f};
  {
    TextureFileWriter writer(path, info);
    writer.append(b.ao, b.inside, b.light);
    writer.commit();
  }
  const TextureFileData data = read_texture_file(path);
  ASSERT_TRUE(data.info.light.has_value());
  // Half precision in the file (docs/BAKING.md): each value rounded once.
  const auto stored = [](const std::vector<float>& values) {
    std::vector<float> out(values.size());
    for (std::size_t k = 0; k < out.size(); ++k) out[k] = stored_texture_value(values[k]);
    return out;
  };
  EXPECT_EQ(data.light, stored(b.light));
  EXPECT_EQ(data.ao, stored(b.ao));
  EXPECT_EQ(data.info.light->max, stored_texture_value(b.result.light_max));
  const double n = std::sqrt(0.04 + 0.16 + 1.0);
  EXPECT_NEAR(data.info.light->direction[0], 0.2 / n, 1e-6);
  EXPECT_NEAR(data.info.light->direction[2], 1.0 / n, 1e-6);
  ::unlink(path.c_str());
  ::rmdir(dir);
}

}  // namespace
}  // namespace vicinity
