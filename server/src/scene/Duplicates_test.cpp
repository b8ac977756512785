#include "scene/Duplicates.h"

#include <gtest/gtest.h>

#include <cmath>

#include "scene/Crop.h"
#include "scene/SceneHash.h"
#include "scene/SceneBuilder.h"
#include "scene/TestFiles.h"

namespace vicinity {
namespace {

using testing::ids;

// Particles at the given x (y = z = 0) with the given radii, attribute "v" = the row's index.
Scene scene_of(const std::vector<double>& xs, const std::vector<double>& radii, bool keep_duplicates = false) {
  ColumnLayout layout;
  layout.has_radius = true;
  layout.attribute_names = {"v"};
  LoadOptions options;
  options.keep_duplicates = keep_duplicates;
  SceneBuilder b("dups", "test", options, layout);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double p[3] = {xs[i], 0, 0};
    const float v = static_cast<float>(i);
    b.add(p, radii[i], &v, RecordRef::line(i + 1));
  }
  return std::move(b).finish();
}

TEST(Duplicates, BitEqualCentreAndRadiusRepeatTheFirst) {
  // 0 and 3 equal; 1, 4 and 5 equal; 2 has 1's centre but another radius; 6 differs by one ulp.
  const double next = static_cast<double>(std::nextafter(2.0f, 3.0f));
  const Scene s = scene_of({1, 2, 2, 1, 2, 2, next}, {0.5, 0.25, 0.3, 0.5, 0.25, 0.25, 0.25});
  EXPECT_EQ(std::vector<std::uint32_t>(s.duplicates().begin(), s.duplicates().end()), (std::vector<std::uint32_t>{3, 4, 5}));
  EXPECT_FALSE(s.keeps_duplicates());
  // Every crop leaves them out; the first of each group stays, with its own attribute value.
  EXPECT_EQ(ids(select(s, {})), (std::vector<std::uint32_t>{0, 1, 2, 6}));
  Crop range;
  range.attribute = AttributeRange{"v", 0.f, 4.f};
  EXPECT_EQ(ids(select(s, range)), (std::vector<std::uint32_t>{0, 1, 2}));
  // They stay in the scene: every row keeps its attribute.
  EXPECT_EQ(s.size(), 7u);
  EXPECT_EQ(s.find_attribute("v")->values[5], 5.f);
}

TEST(Duplicates, KeptWhenAsked) {
  const Scene s = scene_of({1, 1, 1}, {0.5, 0.5, 0.5}, true);
  EXPECT_EQ(s.duplicates().size(), 2u);
  EXPECT_TRUE(s.keeps_duplicates());
  EXPECT_TRUE(select(s, {}).selects_all());
  EXPECT_EQ(select(s, {}).size(), 3u);
}

// Textures baked with the duplicates traced once have fewer rows than with them kept: the
// geometry hash tells the two apart, and is unchanged for a scene without duplicates.
TEST(Duplicates, TracedOnceIsAnotherGeometryThanKept) {
  EXPECT_NE(geometry_hash(scene_of({1, 1, 2}, {0.5, 0.5, 0.5})), geometry_hash(scene_of({1, 1, 2}, {0.5, 0.5, 0.5}, true)));
  EXPECT_EQ(geometry_hash(scene_of({1, 3, 2}, {0.5, 0.5, 0.5})), geometry_hash(scene_of({1, 3, 2}, {0.5, 0.5, 0.5}, true)));
}

TEST(Duplicates, AllAtOnePointLeaveOne) {
  std::vector<float> zeros(10000, 0.f);
  const auto d = find_duplicates(zeros, zeros, zeros, {});
  ASSERT_EQ(d.size(), 9999u);
  EXPECT_EQ(d.front(), 1u);
  EXPECT_EQ(d.back(), 9999u);
  // Negative zero is another bit pattern: not a duplicate of +0.
  const std::vector<float> signs = {0.f, -0.f}, zero2 = {0.f, 0.f};
  EXPECT_TRUE(find_duplicates(signs, zero2, zero2, {}).empty());
}

TEST(Duplicates, LatticeHasNone) {
  std::vector<float> x, y, z;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j)
      for (int k = 0; k < 40; ++k) x.push_back(i * 0.5f), y.push_back(j * 0.5f), z.push_back(k * 0.5f);
  EXPECT_TRUE(find_duplicates(x, y, z, {}).empty());
  x.push_back(3.5f), y.push_back(0.f), z.push_back(19.5f);
  EXPECT_EQ(find_duplicates(x, y, z, {}), (std::vector<std::uint32_t>{64000}));
}

}  // namespace
}  // namespace vicinity
