#include "trace/SphereBvh.h"

#include <gtest/gtest.h>

#include "scene/Generators.h"

namespace vicinity {
namespace {

EmbreeDevice& device() {
  static EmbreeDevice d;
  return d;
}

std::uint32_t first_hit(const SphereBvh& bvh, Vec3f origin, Vec3f dir) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  rh.ray.org_x = origin.x, rh.ray.org_y = origin.y, rh.ray.org_z = origin.z;
  rh.ray.dir_x = dir.x, rh.ray.dir_y = dir.y, rh.ray.dir_z = dir.z;
  rh.ray.tnear = 0, rh.ray.tfar = 1e30f, rh.ray.mask = ~0u;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(bvh.handle(), &context, &rh);
  return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? ~0u : bvh.particle(rh.hit.primID);
}

TEST(SphereBvh, WholeSceneAndMapping) {
  GeneratorParams p;
  p.distance = 4;
  const Scene pair = generate(GeneratorKind::Pair, p);  // centres at x = -2, 2 (local frame: same)
  const SphereBvh bvh(device(), pair, CropSelection::all(pair.size()));
  EXPECT_EQ(bvh.size(), 2u);
  EXPECT_DOUBLE_EQ(bvh.mean_radius(), 1.0);
  EXPECT_EQ(bvh.local_bounds().lo, Vec3f(-3, -1, -1));
  EXPECT_EQ(first_hit(bvh, {2, 0, -10}, {0, 0, 1}), 1u);
  EXPECT_EQ(first_hit(bvh, {-2, 0, -10}, {0, 0, 1}), 0u);
  EXPECT_EQ(first_hit(bvh, {0, 0, -10}, {0, 0, 1}), ~0u);
  EXPECT_GT(bvh.stats().bvh_bytes, 0);
}

TEST(SphereBvh, CropBuildsOverTheSubsetOnly) {
  GeneratorParams p;
  p.distance = 4;
  const Scene pair = generate(GeneratorKind::Pair, p);
  const SphereBvh bvh(device(), pair, CropSelection::of({1}));
  EXPECT_EQ(bvh.size(), 1u);
  EXPECT_EQ(bvh.particle(0), 1u);
  EXPECT_EQ(first_hit(bvh, {-2, 0, -10}, {0, 0, 1}), ~0u);  // cropped away
  EXPECT_EQ(first_hit(bvh, {2, 0, -10}, {0, 0, 1}), 1u);
  EXPECT_EQ(bvh.local_bounds().lo, Vec3f(1, -1, -1));
}

TEST(SphereBvh, EmptySelectionIsAValidEmptyBvh) {
  const Scene one = generate(GeneratorKind::Sphere, {});
  const SphereBvh bvh(device(), one, CropSelection::of({}));
  EXPECT_EQ(bvh.size(), 0u);
  EXPECT_EQ(first_hit(bvh, {0, 0, -10}, {0, 0, 1}), ~0u);
}

}  // namespace
}  // namespace vicinity
