// Categorical colouring: CPK colours for elements, the qualitative palette for other labels, and
// a rendered frame whose pixels show exactly those colours.
#include "render/CategoricalColors.h"

#include <gtest/gtest.h>

#include "render/RenderTesting.h"

namespace vicinity {
namespace {

using testing::looking;
using testing::render_on;
using testing::small_settings;

TEST(CategoricalColors, ElementsGetCpkAndOthersThePalette) {
  Attribute element{"element", {}, {"C", "O", "X", "H"}};
  const std::vector<Vec3f> c = categorical_colors_srgb(element);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(packed_rgb(c[0]), 0x909090u);  // carbon grey
  EXPECT_EQ(packed_rgb(c[1]), 0xFF0D0Du);  // oxygen red
  EXPECT_EQ(packed_rgb(c[2]), 0x1F77B4u);  // no CPK colour: the palette's first
  EXPECT_EQ(packed_rgb(c[3]), 0xFFFFFFu);
  Attribute residues{"resname", {}, {"ALA", "GLY"}};
  const std::vector<Vec3f> r = categorical_colors_srgb(residues);
  EXPECT_EQ(packed_rgb(r[0]), 0x1F77B4u);
  EXPECT_EQ(packed_rgb(r[1]), 0xFF7F0Eu);
  EXPECT_EQ(packed_rgb(*cpk_color_srgb("cl")), 0x1FF01Fu);
  EXPECT_FALSE(cpk_color_srgb("Zz"));
}

TEST(CategoricalColors, LutGivesEachIndexItsColourAndAnythingElseTheNanColour) {
  ColorMapping m;
  m.category_srgb = {{1, 0, 0}, {0, 0, 1}};
  const ColorLut lut(m);
  EXPECT_EQ(lut.lookup(0.f), srgb_to_linear(Vec3f{1, 0, 0}));
  EXPECT_EQ(lut.lookup(1.f), srgb_to_linear(Vec3f{0, 0, 1}));
  EXPECT_EQ(lut.lookup(2.f), m.linear_rgb(std::nanf("")));
  EXPECT_EQ(lut.lookup(-1.f), m.linear_rgb(std::nanf("")));
  EXPECT_EQ(m.linear_rgb(1.f), lut.lookup(1.f));
}

TEST(CategoricalColors, FramesShowTheCpkColourOfEachAtom) {
  ColumnLayout layout;
  layout.has_radius = true;
  layout.attribute_names = {"element"};
  layout.categorical = {true};
  SceneBuilder b("atoms", "test", {}, layout);
  const double left[3] = {-1.5, 0, 0}, right[3] = {1.5, 0, 0};
  const float o = b.label(0, "O", RecordRef::line(1));
  b.add(left, 1.0, &o, RecordRef::line(1));
  const float c = b.label(0, "C", RecordRef::line(2));
  b.add(right, 1.0, &c, RecordRef::line(2));
  const Scene scene = std::move(b).finish();

  RenderSettings s = small_settings(64, 32);
  s.shading.attribute = "element";
  s.shading.ambient = 1.f;  // flat: each pixel is its particle's colour
  s.shading.diffuse = 0.f;
  const Frame f = render_on(1, scene, looking({0, 0, 10}, {0, 0, 0}, 30), s);
  const auto pixel = [&](int x, int y) {
    const std::size_t i = 3 * (static_cast<std::size_t>(y) * 64 + static_cast<std::size_t>(x));
    return Vec3f{f.linear_rgb[i], f.linear_rgb[i + 1], f.linear_rgb[i + 2]};
  };
  // The spheres' centres project to x = 32 -+ 1.5 / (10 tan 15deg) * 16 = 32 -+ 8.96.
  const Vec3f red = srgb_to_linear(Vec3f{1.f, 13 / 255.f, 13 / 255.f}), grey = srgb_to_linear(Vec3f{144 / 255.f, 144 / 255.f, 144 / 255.f});
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(pixel(23, 16)[k], red[k], 1e-5) << k;
    EXPECT_NEAR(pixel(41, 16)[k], grey[k], 1e-5) << k;
  }
}

}  // namespace
}  // namespace vicinity
