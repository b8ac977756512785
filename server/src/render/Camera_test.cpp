#include "render/Camera.h"

#include <gtest/gtest.h>

#include "base/InputError.h"

namespace vicinity {
namespace {

TEST(Camera, CentreRayLooksAtTheTarget) {
  CameraParams p;
  p.eye = {1, 2, 3};
  p.look_at = {4, 6, 3};
  const Camera cam(p, 101, 51);
  Vec3d o, d;
  cam.ray(50.5, 25.5, {}, o, d);
  EXPECT_EQ(o, p.eye);
  EXPECT_NEAR(d.x, 0.6, 1e-12);
  EXPECT_NEAR(d.y, 0.8, 1e-12);
  EXPECT_NEAR(d.z, 0.0, 1e-12);
}

TEST(Camera, FieldOfViewSpansTheImageHeight) {
  CameraParams p;
  p.eye = {0, 0, 0};
  p.look_at = {0, 1, 0};
  p.fov_deg = 90;
  const Camera cam(p, 200, 100);
  Vec3d o, top, right;
  cam.ray(100, 0, {}, o, top);     // top edge: 45 degrees up
  cam.ray(200, 50, {}, o, right);  // right edge: atan(2) sideways (aspect 2)
  EXPECT_NEAR(top.z, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(right.x / right.y, 2.0, 1e-12);
}

TEST(Camera, OrthographicRaysAreParallelAndShiftedByTheOrigin) {
  CameraParams p;
  p.eye = {0, 0, 10};
  p.look_at = {0, 0, 0};
  p.up = {0, 1, 0};
  p.ortho_height = 4;
  const Camera cam(p, 100, 100);
  Vec3d o, d;
  cam.ray(100, 0, {1, 1, 1}, o, d);  // top-right corner
  EXPECT_EQ(d, Vec3d(0, 0, -1));
  EXPECT_NEAR(o.x, 2 - 1, 1e-12);  // view half-width 2 (x flips: looking down -z with up +y, right is +x)
  EXPECT_NEAR(o.y, 2 - 1, 1e-12);
  EXPECT_NEAR(o.z, 10 - 1, 1e-12);
}

TEST(Camera, FramingSeesEveryCorner) {
  const Bounds3d b({-1, -2, 0}, {3, 2, 1});
  const CameraParams p = CameraParams::framing(b, 16.0 / 9.0);
  const Camera cam(p, 160, 90);
  for (int i = 0; i < 8; ++i) {
    const Vec3d corner{(i & 1) ? b.hi.x : b.lo.x, (i & 2) ? b.hi.y : b.lo.y, (i & 4) ? b.hi.z : b.lo.z};
    const Vec3d v = corner - p.eye;
    const double depth = dot(v, cam.forward());
    ASSERT_GT(depth, 0);
    const double half_h = std::tan(0.5 * p.fov_deg * M_PI / 180);
    EXPECT_LT(std::abs(dot(v, cam.up()) / depth), half_h) << i;
    EXPECT_LT(std::abs(dot(v, cam.right()) / depth), half_h * 16 / 9) << i;
  }
}

TEST(Camera, DegenerateCamerasAreErrors) {
  CameraParams same;
  same.eye = same.look_at = {1, 1, 1};
  EXPECT_THROW(Camera(same, 10, 10), InputError);
  CameraParams parallel;
  parallel.eye = {0, 0, 5};
  parallel.look_at = {0, 0, 0};
  parallel.up = {0, 0, 2};
  EXPECT_THROW(Camera(parallel, 10, 10), InputError);
  CameraParams fov;
  fov.fov_deg = 180;
  EXPECT_THROW(Camera(fov, 10, 10), InputError);
  CameraParams ortho;
  ortho.ortho_height = 0;
  EXPECT_THROW(Camera(ortho, 10, 10), InputError);
}

}  // namespace
}  // namespace vicinity

namespace vicinity {
namespace {

TEST(Camera, FramingWithEachUpAxisSeesEveryCornerFromAbove) {
  const Bounds3d b({-1, -2, 0}, {3, 2, 1});
  const CameraParams z = CameraParams::framing(b, 16.0 / 9.0);
  EXPECT_EQ(z.up, Vec3d(0, 0, 1));
  for (const char* name : {"x", "y", "z", "-x", "-y", "-z", "+y"}) {
    const Vec3d up = *up_axis_from_name(name);
    const CameraParams p = CameraParams::framing(b, 16.0 / 9.0, 40.0, up);
    EXPECT_EQ(p.up, up) << name;
    EXPECT_NEAR(length(p.eye - b.centre()), length(z.eye - b.centre()), 1e-9) << name;  // same distance
    EXPECT_NEAR(dot(normalize(p.eye - b.centre()), up), dot(normalize(z.eye - b.centre()), Vec3d(0, 0, 1)), 1e-12) << name;
    const Camera cam(p, 160, 90);
    for (int i = 0; i < 8; ++i) {
      const Vec3d corner{(i & 1) ? b.hi.x : b.lo.x, (i & 2) ? b.hi.y : b.lo.y, (i & 4) ? b.hi.z : b.lo.z};
      const Vec3d v = corner - p.eye;
      const double depth = dot(v, cam.forward());
      ASSERT_GT(depth, 0) << name;
      const double half_h = std::tan(0.5 * p.fov_deg * M_PI / 180);
      EXPECT_LT(std::abs(dot(v, cam.up()) / depth), half_h) << name << " " << i;
      EXPECT_LT(std::abs(dot(v, cam.right()) / depth), half_h * 16 / 9) << name << " " << i;
    }
  }
  EXPECT_FALSE(up_axis_from_name("w"));
  EXPECT_FALSE(up_axis_from_name(""));
}

}  // namespace
}  // namespace vicinity
