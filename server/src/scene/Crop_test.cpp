#include "scene/Crop.h"
#include "scene/SceneHash.h"

#include <gtest/gtest.h>

#include <limits>

#include "scene/SceneBuilder.h"
#include "scene/TestFiles.h"

namespace vicinity {
namespace {

using testing::expect_input_error;
using testing::ids;

// A 10-particle row along x at `offset`, attribute "v" = index (particle 7 has NaN).
Scene row(double offset = 0) {
  ColumnLayout layout;
  layout.has_radius = true;
  layout.attribute_names = {"v"};
  SceneBuilder b("row", "test", {}, layout);
  for (int i = 0; i < 10; ++i) {
    const double p[3] = {offset + i, offset, offset};
    const float v = i == 7 ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(i);
    b.add(p, 0.25, &v, RecordRef::line(static_cast<std::uint64_t>(i) + 1));
  }
  return std::move(b).finish();
}

TEST(Crop, EmptyCropSelectsAllWithoutAnIndexList) {
  const Scene s = row();
  const CropSelection all = select(s, {});
  EXPECT_TRUE(all.selects_all());
  EXPECT_EQ(all.size(), 10u);
  EXPECT_EQ(all[9], 9u);
}

TEST(Crop, BoxAttributeAndBoth) {
  const Scene s = row();
  Crop box;
  box.box = Bounds3d({1.5, -1, -1}, {5.0, 1, 1});
  EXPECT_EQ(ids(select(s, box)), (std::vector<std::uint32_t>{2, 3, 4, 5}));
  Crop range;
  range.attribute = AttributeRange{"v", 4.f, 8.f};
  EXPECT_EQ(ids(select(s, range)), (std::vector<std::uint32_t>{4, 5, 6, 8}));  // NaN (7) is outside any range
  Crop both = box;
  both.attribute = range.attribute;
  EXPECT_EQ(ids(select(s, both)), (std::vector<std::uint32_t>{4, 5}));
}

TEST(Crop, BoxFarFromOriginIsExact) {
  const Scene s = row(1e6);
  Crop box;
  box.box = Bounds3d({1e6 + 2.999, 1e6 - 1, 1e6 - 1}, {1e6 + 3.001, 1e6 + 1, 1e6 + 1});
  EXPECT_EQ(ids(select(s, box)), (std::vector<std::uint32_t>{3}));
}

TEST(Crop, BadCropsNameTheProblem) {
  const Scene s = row();
  Crop unknown;
  unknown.attribute = AttributeRange{"speed", 0, 1};
  expect_input_error([&] { select(s, unknown); }, {"no attribute 'speed'", "the scene has: v"});
  Crop inverted;
  inverted.attribute = AttributeRange{"v", 3, 1};
  expect_input_error([&] { select(s, inverted); }, {"lo <= hi"});
  Crop nan_box;
  nan_box.box = Bounds3d({0, 0, std::numeric_limits<double>::quiet_NaN()}, {1, 1, 1});
  expect_input_error([&] { select(s, nan_box); }, {"box must be finite"});
}

}  // namespace
}  // namespace vicinity

namespace vicinity {
namespace {

TEST(SceneHash, ChangesWithGeometryNotWithAttributes) {
  const Scene a = row(), b = row();
  EXPECT_EQ(geometry_hash(a), geometry_hash(b));
  EXPECT_NE(geometry_hash(a), geometry_hash(row(1.0)));  // moved
  EXPECT_EQ(hash_hex(0xabcull), "0000000000000abc");
}

TEST(SceneHash, CropDescriptionsAreCanonical) {
  Crop c;
  EXPECT_EQ(describe(c), "all");
  c.attribute = AttributeRange{"v", 0.5f, 2.f};
  EXPECT_EQ(describe(c), "attribute v in [0.5, 2]");
  c.box = Bounds3d({0, 0, 0}, {1, 2, 3});
  EXPECT_EQ(describe(c), "box 0,0,0..1,2,3; attribute v in [0.5, 2]");
}

}  // namespace
}  // namespace vicinity

namespace vicinity {
namespace {

// Five particles with a categorical "element" (labels in order of first appearance: C, O, N).
Scene molecule() {
  ColumnLayout layout;
  layout.has_radius = true;
  layout.attribute_names = {"element", "v"};
  layout.categorical = {true, false};
  SceneBuilder b("molecule", "test", {}, layout);
  const char* elements[] = {"C", "O", "C", "N", "O"};
  for (int i = 0; i < 5; ++i) {
    const double p[3] = {static_cast<double>(i), 0, 0};
    const RecordRef where = RecordRef::line(static_cast<std::uint64_t>(i) + 1);
    const float values[2] = {b.label(0, elements[i], where), static_cast<float>(i)};
    b.add(p, 0.25, values, where);
  }
  return std::move(b).finish();
}

TEST(Crop, LabelsOfACategoricalAttribute) {
  const Scene s = molecule();
  const Attribute* element = s.find_attribute("element");
  ASSERT_NE(element, nullptr);
  EXPECT_EQ(element->labels, (std::vector<std::string>{"C", "O", "N"}));
  EXPECT_EQ(element->values, (std::vector<float>{0, 1, 0, 2, 1}));
  Crop crop;
  crop.attribute = AttributeRange{"element", 0, 0, {"O", "N"}};
  EXPECT_EQ(ids(select(s, crop)), (std::vector<std::uint32_t>{1, 3, 4}));
  EXPECT_EQ(describe(crop), "attribute element in {O,N}");
  crop.attribute->labels = {"C"};
  EXPECT_EQ(ids(select(s, crop)), (std::vector<std::uint32_t>{0, 2}));
}

TEST(Crop, LabelErrorsNameTheLabelsThatExist) {
  const Scene s = molecule();
  Crop unknown;
  unknown.attribute = AttributeRange{"element", 0, 0, {"C", "Zz"}};
  expect_input_error([&] { select(s, unknown); }, {"crop: attribute 'element' has no label 'Zz' (its labels: C, O, N)"});
  Crop numeric;
  numeric.attribute = AttributeRange{"v", 0, 0, {"C"}};
  expect_input_error([&] { select(s, numeric); }, {"crop: attribute 'v' is numeric, not categorical: give a range NAME:LO:HI"});
}

}  // namespace
}  // namespace vicinity
