#include "bake/Sampling.h"

#include <gtest/gtest.h>

#include "bake/TexelRays.h"
#include "math/Rng.h"
#include "textures/UvMapping.h"

namespace vicinity {
namespace {

TEST(Sampling, BasisIsOrthonormalForEveryNormal) {
  Rng rng(1, 0);
  for (int k = 0; k < 5000; ++k) {
    const Vec3f n = k < 4 ? Vec3f(0, 0, k == 0 ? 1.f : k == 1 ? -1.f : k == 2 ? 0.f : -0.f)
                          : direction_of_uv(rng.uniform_float(), rng.uniform_float());
    if (k >= 2 && k < 4) continue;  // (0, 0, +-0) is not a unit normal
    Vec3f t, b;
    orthonormal_basis(n, t, b);
    ASSERT_NEAR(length(t), 1.f, 1e-6f) << k;
    ASSERT_NEAR(length(b), 1.f, 1e-6f);
    ASSERT_NEAR(dot(t, n), 0.f, 1e-6f);
    ASSERT_NEAR(dot(b, n), 0.f, 1e-6f);
    ASSERT_NEAR(dot(t, b), 0.f, 1e-6f);
  }
}

TEST(Sampling, ConcentricDiscCoversTheDiscUniformly) {
  // The centre and edge midpoints of the square go where the map says, every point lands in the
  // disc, and the map preserves area: a quarter of uniform points lie within radius 1/2, and a
  // quarter in each quadrant.
  float x, y;
  concentric_disc(0.5f, 0.5f, x, y);
  EXPECT_EQ(x, 0.f);
  EXPECT_EQ(y, 0.f);
  concentric_disc(1.f, 0.5f, x, y);  // a = 1, b = 0: (1, 0)
  EXPECT_NEAR(x, 1.f, 1e-6f);
  EXPECT_NEAR(y, 0.f, 1e-6f);
  concentric_disc(0.5f, 0.f, x, y);  // a = 0, b = -1: (0, -1)
  EXPECT_NEAR(x, 0.f, 1e-6f);
  EXPECT_NEAR(y, -1.f, 1e-6f);
  Rng rng(3, 0);
  int inner = 0, quadrant[4] = {0, 0, 0, 0};
  const int count = 100000;
  for (int k = 0; k < count; ++k) {
    concentric_disc(rng.uniform_float(), rng.uniform_float(), x, y);
    ASSERT_LE(x * x + y * y, 1.f + 1e-6f);
    inner += x * x + y * y < 0.25f;
    ++quadrant[(x < 0) + 2 * (y < 0)];
  }
  EXPECT_NEAR(static_cast<double>(inner) / count, 0.25, 0.005);
  for (int q : quadrant) EXPECT_NEAR(static_cast<double>(q) / count, 0.25, 0.005);
}

// Cosine-distributed: the mean of cos(theta) is 2/3, of cos^2 is 1/2, and none is below the horizon.
TEST(Sampling, CosineDirectionsHaveTheCosineMoments) {
  const Vec3f n = normalize(Vec3f(0.3f, -0.5f, 0.8f));
  Vec3f t, b;
  orthonormal_basis(n, t, b);
  Rng rng(2, 0);
  double m1 = 0, m2 = 0;
  const int count = 200000;
  for (int k = 0; k < count; ++k) {
    const Vec3f d = cosine_direction(n, t, b, rng.uniform_float(), rng.uniform_float());
    ASSERT_NEAR(length(d), 1.f, 2e-6f);
    const double c = dot(d, n);
    ASSERT_GE(c, -1e-6);
    m1 += c;
    m2 += c * c;
  }
  EXPECT_NEAR(m1 / count, 2.0 / 3.0, 3e-3);
  EXPECT_NEAR(m2 / count, 0.5, 3e-3);
}

// The live bake draws one texel's rays by skipping the numbers of the texels before it: that is
// exact only if generate() draws what draws() says, for square and other counts, with and
// without the shuffled positions of adaptive sampling.
TEST(TexelRays, DrawsSaysHowManyNumbersGenerateTakes) {
  TexelRays rays(64);
  rays.set_sphere({1, 2, 3}, 0.5f);
  for (const int count : {1, 2, 4, 9, 10, 49, 64})
    for (const bool shuffle : {false, true}) {
      Rng drawn(11u, 22u), skipped(11u, 22u);
      rays.generate(3, 5, 16, count, drawn, Background{}, shuffle);
      skipped.advance(TexelRays::draws(count, shuffle));
      EXPECT_EQ(drawn, skipped) << count << (shuffle ? " shuffled" : "");
    }
}

}  // namespace
}  // namespace vicinity
