#include "bake/Sampling.h"

#include <gtest/gtest.h>

#include "math/Rng.h"
#include "textures/UvMapping.h"

namespace vicinity {
namespace {

TEST(Sampling, BasisIsOrthonormalForEveryNormal) {
  Rng rng(1, 0);
  for (int k = 0; k < 5000; ++k) {
    const Vec3d n = k < 2 ? Vec3d(0, 0, k == 0 ? 1 : -1) : direction_of_uv(rng.uniform_double(), rng.uniform_double());
    Vec3d t, b;
    orthonormal_basis(n, t, b);
    ASSERT_NEAR(length(t), 1.0, 1e-12);
    ASSERT_NEAR(length(b), 1.0, 1e-12);
    ASSERT_NEAR(dot(t, n), 0.0, 1e-12);
    ASSERT_NEAR(dot(b, n), 0.0, 1e-12);
    ASSERT_NEAR(dot(t, b), 0.0, 1e-12);
  }
}

// Cosine-distributed: the mean of cos(theta) is 2/3, of cos^2 is 1/2, and none is below the horizon.
TEST(Sampling, CosineDirectionsHaveTheCosineMoments) {
  const Vec3d n = normalize(Vec3d(0.3, -0.5, 0.8));
  Vec3d t, b;
  orthonormal_basis(n, t, b);
  Rng rng(2, 0);
  double m1 = 0, m2 = 0;
  const int count = 200000;
  for (int k = 0; k < count; ++k) {
    const Vec3d d = cosine_direction(n, t, b, rng.uniform_double(), rng.uniform_double());
    ASSERT_NEAR(length(d), 1.0, 1e-6);  // the angle's sine and cosine are single precision
    const double c = dot(d, n);
    ASSERT_GE(c, 0.0);
    m1 += c;
    m2 += c * c;
  }
  EXPECT_NEAR(m1 / count, 2.0 / 3.0, 3e-3);
  EXPECT_NEAR(m2 / count, 0.5, 3e-3);
}

}  // namespace
}  // namespace vicinity
