#include "trace/SphereIntersect.h"

#include <gtest/gtest.h>

namespace vicinity {
namespace {

TEST(SphereIntersect, HeadOnHitFromOutside) {
  const SphereHit h = intersect_sphere({0, 0, -10}, {0, 0, 1}, {0, 0, 0}, 1.0);
  ASSERT_TRUE(h.hit);
  EXPECT_FALSE(h.from_inside);
  EXPECT_DOUBLE_EQ(h.t, 9.0);
  EXPECT_EQ(h.normal, Vec3d(0, 0, -1));
}

TEST(SphereIntersect, FromInsideHitsTheFarWall) {
  const SphereHit h = intersect_sphere({0, 0, 0.25}, {0, 0, 1}, {0, 0, 0}, 1.0);
  ASSERT_TRUE(h.hit);
  EXPECT_TRUE(h.from_inside);
  EXPECT_DOUBLE_EQ(h.t, 0.75);
  EXPECT_EQ(h.normal, Vec3d(0, 0, 1));
}

TEST(SphereIntersect, MissesAndBehindTheOrigin) {
  EXPECT_FALSE(intersect_sphere({0, 2, -10}, {0, 0, 1}, {0, 0, 0}, 1.0).hit);
  EXPECT_FALSE(intersect_sphere({0, 0, 10}, {0, 0, 1}, {0, 0, 0}, 1.0).hit);  // sphere behind
}

// The case the robust form exists for: a tiny sphere far away. Naively, o + t d - c loses every
// digit of the radius (t = 1e8, r = 1e-6: t's ulp is 1.5e-8); the robust offset does not.
TEST(SphereIntersect, TinySphereFarAwayKeepsItsNormal) {
  const double r = 1e-6;
  const Vec3d dir = normalize(Vec3d(0, 0.6e-14, 1));  // hits 0.6 r off the axis
  const SphereHit h = intersect_sphere({0, 0, -1e8}, dir, {0, 0, 0}, r);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(length(h.offset), r, 1e-12 * r);
  EXPECT_NEAR(h.normal.y, 0.6, 1e-6);
  EXPECT_NEAR(h.normal.z, -0.8, 1e-6);
  EXPECT_NEAR(h.t, 1e8 - 0.8 * r, 1e-8);
}

TEST(SphereIntersect, GrazingAndTangentRaysStayFinite) {
  for (double y : {1.0 - 1e-15, 1.0 - 1e-9, 1.0, 1.0 - 1e-3}) {
    const SphereHit h = intersect_sphere({-5, y, 0}, {1, 0, 0}, {0, 0, 0}, 1.0);
    ASSERT_TRUE(h.hit) << y;
    EXPECT_TRUE(std::isfinite(h.t) && is_finite(h.normal)) << y;
    EXPECT_NEAR(length(h.normal), 1.0, 1e-12) << y;
    EXPECT_GT(h.normal.y, 0.99) << y;  // at the silhouette the normal points sideways
  }
}

TEST(SphereIntersect, TMinSkipsTheNearRoot) {
  const SphereHit h = intersect_sphere({0, 0, -10}, {0, 0, 1}, {0, 0, 0}, 1.0, 9.5);
  ASSERT_TRUE(h.hit);
  EXPECT_DOUBLE_EQ(h.t, 11.0);
  EXPECT_TRUE(h.from_inside);
}

}  // namespace
}  // namespace vicinity
