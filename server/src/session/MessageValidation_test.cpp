#include "session/MessageValidation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "base/InputError.h"
#include "scene/Generators.h"

namespace vicinity::session {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The field an InputError names, or "" if `f` did not throw one.
std::string field_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.where() ? e.where()->field : "(no field)";
  }
  return "";
}

void set(v1::Vec3* v, double x, double y, double z) {
  v->set_x(x);
  v->set_y(y);
  v->set_z(z);
}

v1::Camera good_camera() {
  v1::Camera c;
  set(c.mutable_eye(), 0, -5, 0);
  set(c.mutable_target(), 0, 0, 0);
  set(c.mutable_up(), 0, 0, 1);
  c.set_fov_deg(40);
  return c;
}

const Scene& scene() {
  static const Scene s = [] {
    GeneratorParams p;
    p.count = 500;
    return generate(GeneratorKind::Fireball, p);
  }();
  return s;
}

TEST(MessageValidation, GoodCamera) {
  const CameraParams p = validate_camera(good_camera());
  EXPECT_EQ(p.eye, Vec3d(0, -5, 0));
  EXPECT_EQ(p.fov_deg, 40);
  EXPECT_FALSE(p.ortho_height);
}

TEST(MessageValidation, BadCameraNamesTheField) {
  auto with = [](auto change) {
    v1::Camera c = good_camera();
    change(c);
    return field_of([&] { validate_camera(c); });
  };
  EXPECT_EQ(with([](v1::Camera& c) { c.mutable_eye()->set_x(kNaN); }), "camera.eye");
  EXPECT_EQ(with([](v1::Camera& c) { c.mutable_target()->set_z(kInf); }), "camera.target");
  EXPECT_EQ(with([](v1::Camera& c) { c.mutable_up()->set_y(kNaN); }), "camera.up");
  EXPECT_EQ(with([](v1::Camera& c) { c.set_fov_deg(0); }), "camera.fov_deg");
  EXPECT_EQ(with([](v1::Camera& c) { c.set_fov_deg(180); }), "camera.fov_deg");
  EXPECT_EQ(with([](v1::Camera& c) { c.set_fov_deg(kNaN); }), "camera.fov_deg");
  EXPECT_EQ(with([](v1::Camera& c) { c.set_fov_deg(-3); }), "camera.fov_deg");
  EXPECT_EQ(with([](v1::Camera& c) { c.clear_eye(); }), "camera.eye");
  EXPECT_EQ(with([](v1::Camera& c) { set(c.mutable_target(), 0, -5, 0); }), "camera.target");
  EXPECT_EQ(with([](v1::Camera& c) { set(c.mutable_up(), 0, 1, 0); }), "camera.up");  // parallel to the view
  EXPECT_EQ(with([](v1::Camera& c) { c.set_orthographic(true); }), "camera.ortho_height");
  EXPECT_EQ(with([](v1::Camera& c) { c.set_orthographic(true), c.set_ortho_height(2); }), "");
}

TEST(MessageValidation, Viewport) {
  const SessionConfig limits;
  v1::Hello h;
  h.set_protocol_version(kProtocolVersion);
  h.set_viewport_width(640);
  h.set_viewport_height(480);
  EXPECT_EQ(validate_hello(h, limits).viewport.width, 640);
  h.set_viewport_width(0);
  EXPECT_EQ(field_of([&] { validate_hello(h, limits); }), "hello.viewport");
  h.set_viewport_width(100000);
  EXPECT_EQ(field_of([&] { validate_hello(h, limits); }), "hello.viewport");
  h.set_viewport_width(3840);
  h.set_viewport_height(2161);
  EXPECT_EQ(field_of([&] { validate_hello(h, limits); }), "hello.viewport");
  h.set_viewport_height(2160);
  h.set_jpeg_quality(101);
  EXPECT_EQ(field_of([&] { validate_hello(h, limits); }), "hello.jpeg_quality");
}

TEST(MessageValidation, Crop) {
  v1::Crop c;
  EXPECT_TRUE(validate_crop(c, scene()).empty());
  set(c.mutable_box()->mutable_min(), -1, -1, -1);
  set(c.mutable_box()->mutable_max(), 1, 1, 0);
  EXPECT_TRUE(validate_crop(c, scene()).box.has_value());
  set(c.mutable_box()->mutable_max(), 1, -2, 0);
  EXPECT_EQ(field_of([&] { validate_crop(c, scene()); }), "crop.box");
  set(c.mutable_box()->mutable_max(), 1, kNaN, 0);
  EXPECT_EQ(field_of([&] { validate_crop(c, scene()); }), "crop.box.max");
  c.clear_box();
  c.mutable_attribute()->set_name("nope");
  EXPECT_EQ(field_of([&] { validate_crop(c, scene()); }), "crop.attribute.name");
  c.mutable_attribute()->set_name(scene().attributes().at(0).name);
  c.mutable_attribute()->mutable_range()->set_lo(2);
  c.mutable_attribute()->mutable_range()->set_hi(1);
  EXPECT_EQ(field_of([&] { validate_crop(c, scene()); }), "crop.attribute.range");
  c.mutable_attribute()->add_labels("C");  // the generated scene's attributes are numeric
  EXPECT_EQ(field_of([&] { validate_crop(c, scene()); }), "crop.attribute.labels");
}

TEST(MessageValidation, Edges) {
  v1::Edges e;
  e.set_enabled(true);
  e.set_threshold(2);
  EXPECT_EQ(validate_edges(e).kernel, 3);
  e.set_kernel(4);
  EXPECT_EQ(field_of([&] { validate_edges(e); }), "edges.kernel");
  e.set_kernel(5);
  e.set_threshold(0);
  EXPECT_EQ(field_of([&] { validate_edges(e); }), "edges.threshold");
  e.set_threshold(kNaN);
  EXPECT_EQ(field_of([&] { validate_edges(e); }), "edges.threshold");
}

TEST(MessageValidation, Shading) {
  v1::Shading s;
  EXPECT_FALSE(validate_shading(s, scene()).shading.attribute);
  s.set_attribute("nope");
  EXPECT_EQ(field_of([&] { validate_shading(s, scene()); }), "shading.attribute");
  s.set_attribute(scene().attributes().at(0).name);
  s.set_colormap("rainbow");
  EXPECT_EQ(field_of([&] { validate_shading(s, scene()); }), "shading.colormap");
  s.set_colormap("magma");
  EXPECT_EQ(validate_shading(s, scene()).shading.mapping.kind, ColorMapKind::Magma);
  s.mutable_range()->set_lo(kInf);
  EXPECT_EQ(field_of([&] { validate_shading(s, scene()); }), "shading.range");
  s.clear_range();
  set(s.mutable_light_dir(), 0, 0, 0);
  EXPECT_EQ(field_of([&] { validate_shading(s, scene()); }), "shading.light_dir");
}

}  // namespace
}  // namespace vicinity::session
