#include "scene/SceneBuilder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "scene/TestFiles.h"

namespace vicinity {
namespace {

using testing::expect_input_error;

ColumnLayout layout_with(bool radius, std::vector<std::string> attributes = {}) {
  ColumnLayout layout;
  layout.has_radius = radius;
  layout.attribute_names = std::move(attributes);
  return layout;
}

void add(SceneBuilder& b, double x, double y, double z, double r, std::initializer_list<float> attrs = {}, std::uint64_t line = 1) {
  const double p[3] = {x, y, z};
  b.add(p, r, attrs.begin(), RecordRef::line(line));
}

TEST(SceneBuilder, OriginIsBoundsCentreAndPositionsAreRelative) {
  SceneBuilder b("t", "test", {}, layout_with(true));
  add(b, 1, 2, 3, 0.5);
  add(b, 3, 2, 3, 0.5);
  const Scene s = std::move(b).finish();
  EXPECT_EQ(s.origin(), Vec3d(2, 2, 3));
  EXPECT_EQ(s.local_position(0), Vec3f(-1, 0, 0));
  EXPECT_EQ(s.position(1), Vec3d(3, 2, 3));
  EXPECT_EQ(s.bounds().lo, Vec3d(0.5, 1.5, 2.5));
  EXPECT_EQ(s.bounds().hi, Vec3d(3.5, 2.5, 3.5));
}

// A scene at 1e6 keeps the relative precision of the same scene at 0: float32 absolute
// coordinates there would be quantised to 0.0625; here the error stays within a float32 ulp of
// the scene's extent (0.1 -> 7.5e-9), as for the scene at the origin.
TEST(SceneBuilder, AGivenOriginIsTheFrameAndKeepsUnmovedParticlesBitForBit) {
  // Two steps: the second particle moves far, so the bounds (and their centre) differ; in one
  // given frame the first particle's floats are the same in both, and not in their own frames.
  LoadOptions frame;
  frame.origin = Vec3d{1000.1, -3.7, 2.2};
  const auto step = [&](double x, const LoadOptions& options) {
    SceneBuilder builder("t", "test", options, layout_with(true));
    add(builder, 1000.123456789, -3.3, 2.9, 0.5);
    add(builder, x, 0, 0, 0.5);
    return std::move(builder).finish();
  };
  const Scene a = step(1001, frame), b = step(1234.5, frame);
  EXPECT_EQ(a.origin(), *frame.origin);
  EXPECT_EQ(b.origin(), *frame.origin);
  EXPECT_EQ(a.local_position(0), b.local_position(0));
  EXPECT_EQ(a.local_position(0).x, static_cast<float>(1000.123456789 - 1000.1));
  EXPECT_NEAR(b.position(1).x, 1234.5, 1e-4);
  const Scene own_a = step(1001, {}), own_b = step(1234.5, {});
  EXPECT_NE(own_a.origin(), own_b.origin());
  EXPECT_NE(own_a.local_position(0), own_b.local_position(0));
}

TEST(SceneBuilder, FarFromOriginKeepsRelativePrecision) {
  const double offset = 1e6, ulp_of_extent = 0.1 * 0x1p-23;
  SceneBuilder near("near", "test", {}, layout_with(true)), far("far", "test", {}, layout_with(true));
  for (int i = 0; i < 100; ++i) {
    const double x = 0.001 * i, y = 0.0007 * (i % 7), z = -0.0003 * i;
    add(near, x, y, z, 0.0004);
    add(far, offset + x, offset + y, offset + z, 0.0004);
  }
  const Scene a = std::move(near).finish(), b = std::move(far).finish();
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Vec3f d = a.local_position(i) - b.local_position(i);
    EXPECT_LE(std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)}), ulp_of_extent) << i;
    EXPECT_NEAR(b.position(i).x - offset, 0.001 * static_cast<double>(i), ulp_of_extent) << i;
    EXPECT_NEAR(b.position(i).z - offset, -0.0003 * static_cast<double>(i), ulp_of_extent) << i;
  }
  EXPECT_NEAR(b.origin().x - offset, a.origin().x, 1e-9);
}

TEST(SceneBuilder, RejectsCoordinatesBeyondFloatRange) {
  SceneBuilder c("huge.csv", "test", {}, layout_with(true));
  expect_input_error([&] { add(c, 3e38, 0, 0, 1, {}, 2); }, {"huge.csv:2", "field 'x'", "beyond +-1e30"});
  expect_input_error([&] { add(c, 0, 0, 0, 2e30, {}, 3); }, {"huge.csv:3", "field 'radius'", "beyond 1e30"});
}

TEST(SceneBuilder, ConstantRadiusColumnBecomesGlobal) {
  SceneBuilder b("t", "test", {}, layout_with(true));
  add(b, 0, 0, 0, 0.25);
  add(b, 1, 0, 0, 0.25);
  const Scene s = std::move(b).finish();
  EXPECT_FALSE(s.has_per_particle_radius());
  EXPECT_FLOAT_EQ(s.radius(1), 0.25f);
  EXPECT_EQ(s.memory_bytes(), 2u * 3u * sizeof(float));
}

TEST(SceneBuilder, RadiusOptionOverridesFileRadii) {
  LoadOptions options;
  options.radius = 2.0;
  SceneBuilder b("t", "test", options, layout_with(true));
  add(b, 0, 0, 0, 0.25);
  add(b, 1, 0, 0, -7);  // ignored, so not an error
  const Scene s = std::move(b).finish();
  EXPECT_FLOAT_EQ(s.radius(0), 2.f);
  EXPECT_FLOAT_EQ(s.radius(1), 2.f);
}

TEST(SceneBuilder, RejectsNonFinitePositionNamingLineAndField) {
  SceneBuilder b("data.csv", "test", {}, layout_with(true));
  add(b, 0, 0, 0, 1, {}, 2);
  expect_input_error([&] { add(b, 0, std::numeric_limits<double>::quiet_NaN(), 0, 1, {}, 3); },
                     {"data.csv:3", "field 'y'", "nan", "--drop-invalid"});
  expect_input_error([&] { add(b, std::numeric_limits<double>::infinity(), 0, 0, 1, {}, 4); }, {"data.csv:4", "field 'x'", "inf"});
}

TEST(SceneBuilder, RejectsZeroNegativeAndNonFiniteRadius) {
  SceneBuilder b("data.csv", "test", {}, layout_with(true));
  expect_input_error([&] { add(b, 0, 0, 0, 0, {}, 5); }, {"data.csv:5", "field 'radius'", "positive", "got 0"});
  expect_input_error([&] { add(b, 0, 0, 0, -1, {}, 6); }, {"data.csv:6", "got -1"});
  expect_input_error([&] { add(b, 0, 0, 0, std::numeric_limits<double>::infinity(), {}, 7); }, {"data.csv:7", "radius is inf"});
}

TEST(SceneBuilder, DropInvalidCountsDropsAndKeepsSourceIds) {
  LoadOptions options;
  options.drop_invalid = true;
  SceneBuilder b("t", "test", options, layout_with(true, {"a"}));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  add(b, 0, 0, 0, 1, {10.f});
  add(b, nan, 0, 0, 1, {11.f});
  add(b, 2, 0, 0, 1, {12.f});
  add(b, 3, 0, 0, -1, {13.f});
  add(b, 4, 0, 0, 1, {14.f});
  const Scene s = std::move(b).finish();
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s.source_id(0), 0u);
  EXPECT_EQ(s.source_id(1), 2u);
  EXPECT_EQ(s.source_id(2), 4u);
  EXPECT_FLOAT_EQ(s.find_attribute("a")->values[2], 14.f);
  ASSERT_FALSE(s.notes().empty());
  EXPECT_NE(s.notes().back().find("dropped 2 invalid particle(s) of 5"), std::string::npos);
}

TEST(SceneBuilder, IdsAreIndicesWhenNothingIsDropped) {
  SceneBuilder b("t", "test", {}, layout_with(true));
  add(b, 0, 0, 0, 1);
  add(b, 1, 0, 0, 1);
  const Scene s = std::move(b).finish();
  EXPECT_EQ(s.source_id(1), 1u);
  EXPECT_EQ(s.memory_bytes(), 2u * 3u * sizeof(float));  // no id array stored
}

TEST(SceneBuilder, ZeroParticlesIsAnError) {
  SceneBuilder empty("empty.csv", "test", {}, layout_with(true));
  expect_input_error([&] { (void)std::move(empty).finish(); }, {"empty.csv", "no particles"});

  LoadOptions options;
  options.drop_invalid = true;
  SceneBuilder all_bad("bad.csv", "test", options, layout_with(true));
  add(all_bad, 0, 0, 0, -1);
  expect_input_error([&] { (void)std::move(all_bad).finish(); }, {"bad.csv", "all 1 particles are invalid"});
}

TEST(SceneBuilder, MaxParticlesIsEnforced) {
  LoadOptions options;
  options.max_particles = 2;
  SceneBuilder b("big.csv", "test", options, layout_with(true));
  add(b, 0, 0, 0, 1, {}, 2);
  add(b, 1, 0, 0, 1, {}, 3);
  expect_input_error([&] { add(b, 2, 0, 0, 1, {}, 4); }, {"big.csv:4", "more than --max-particles 2"});
  expect_input_error([&] { b.declare_count(3, 3, RecordRef::line(9)); }, {"big.csv:9", "declares 3 particles"});
}

TEST(SceneBuilder, MissingRadiusIsEstimatedAndNoted) {
  SceneBuilder b("t", "test", {}, layout_with(false));
  for (int i = 0; i < 10; ++i) add(b, 2.0 * i, 0, 0, 0);  // spacing 2: touching radius 1
  const Scene s = std::move(b).finish();
  EXPECT_FALSE(s.has_per_particle_radius());
  EXPECT_NEAR(s.global_radius(), 1.0, 1e-6);
  ASSERT_EQ(s.notes().size(), 1u);
  EXPECT_NE(s.notes()[0].find("estimated"), std::string::npos);
  EXPECT_NEAR(s.bounds().lo.x, -1.0, 1e-6);
  EXPECT_NEAR(s.bounds().hi.x, 19.0, 1e-6);
}

}  // namespace
}  // namespace vicinity
