// bake_texels(), the live bake's pass over the texels a view reads: any subset of a particle's
// texels comes out bit for bit as bake() gives them, and the rest added later completes bake()'s
// rows exactly, with and without the hidden-particle probe, for square and other ray counts and
// for bounded rays.
#include "bake/ParticleBaker.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "bake/BakeTesting.h"
#include "textures/TexelMask.h"
#include "math/Rng.h"
#include "scene/Generators.h"

namespace vicinity {
namespace {

bool same_bits(float a, float b) { return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b); }

struct Counts {
  int texels = 0, whole = 0, hidden = 0;
};

Counts check_subsets(const BakeSettings& settings) {
  GeneratorParams p;
  p.count = 3000;
  const Scene ball = generate(GeneratorKind::Fireball, p);  // a closed ball: inside texels, hidden particles
  const SphereBvh bvh(testing::bake_device(), ball, select(ball, {}));
  const SphereGrid grid(bvh);
  ParticleBaker baker(bvh, grid, settings);
  const int res = settings.resolution, texels = res * res;
  const auto n = static_cast<std::size_t>(texels);
  std::vector<float> ref_ao(n), ao(n);
  std::vector<std::uint8_t> ref_inside(n), inside(n);
  std::vector<std::uint64_t> wanted(texel_mask::words(res));
  Rng choose(3u, 4u);
  Counts counts;
  std::uint64_t inside_count = 0;
  for (std::uint32_t prim = 0; prim < bvh.size(); prim += 9) {
    const bool visible_ref = baker.bake(prim, ParticleRows{ref_ao, ref_inside, {}}, inside_count);
    std::fill(wanted.begin(), wanted.end(), 0);
    for (int k = 0; k < texels; ++k)
      if (choose.uniform_float() < 0.15f) texel_mask::set(wanted, k);
    std::fill(ao.begin(), ao.end(), std::numeric_limits<float>::quiet_NaN());
    bool visible = false;
    const ParticleRows rows{ao, inside, {}};
    if (baker.bake_texels(prim, wanted, visible, rows, inside_count) == ParticleBaker::Texels::whole) {
      EXPECT_EQ(visible, visible_ref) << prim;
      ++(visible ? counts.whole : counts.hidden);
      for (int k = 0; k < texels; ++k) EXPECT_TRUE(same_bits(ao[k], ref_ao[k])) << prim << " texel " << k;
      continue;
    }
    ++counts.texels;
    EXPECT_TRUE(visible || settings.hidden_probe == 0) << prim;
    EXPECT_EQ(inside, ref_inside) << prim;
    for (int k = 0; k < texels; ++k) {
      if (inside[k]) EXPECT_EQ(ao[k], 0.f);
      else if (texel_mask::test(wanted, k)) EXPECT_TRUE(same_bits(ao[k], ref_ao[k])) << prim << " texel " << k;
      else EXPECT_TRUE(std::isnan(ao[k])) << "texel " << k << " was not wanted";
    }
    // The rest later, as the live bake's full pass does (the probe's verdict is known by now).
    baker.bake_rest(prim, wanted, visible, rows, inside_count);
    for (int k = 0; k < texels; ++k) EXPECT_TRUE(same_bits(ao[k], ref_ao[k])) << prim << " texel " << k << " after the rest";
  }
  return counts;
}

TEST(ParticleBaker, AnySubsetOfTexelsIsBakedExactlyAsTheWholeParticle) {
  BakeSettings s;
  s.resolution = 8;
  s.samples = 9;
  s.hidden_probe = 2;
  s.seed = 5;
  const Counts probed = check_subsets(s);
  EXPECT_GT(probed.texels, 40);  // the subset path ran, and the probe's two outcomes too
  EXPECT_GT(probed.hidden, 5);
  EXPECT_GT(probed.whole, 5);  // a wanted texel inside another sphere

  s.hidden_probe = 0;
  s.samples = 10;  // not a square: plain random positions, another count of numbers per ray
  EXPECT_GT(check_subsets(s).texels, 40);

  s.max_distance = 3.0f;
  s.hidden_probe = 3;
  EXPECT_GT(check_subsets(s).texels, 40);
}

TEST(ParticleBaker, SettingsWithoutFixedOffsetsBakeTheWholeParticle) {
  BakeSettings s;
  s.resolution = 8;
  s.samples = 16;
  s.adaptive_tolerance = 0.05f;  // texels stop after a varying count of rays
  const Counts adaptive = check_subsets(s);
  EXPECT_EQ(adaptive.texels, 0);
  EXPECT_GT(adaptive.whole, 40);
}

}  // namespace
}  // namespace vicinity
