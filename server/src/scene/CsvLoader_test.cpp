#include <gtest/gtest.h>

#include <cmath>

#include "scene/Loader.h"
#include "scene/TestFiles.h"

namespace vicinity {
namespace {

using testing::expect_input_error;
using testing::write_temp_file;

const std::string kData = VICINITY_TESTDATA_DIR;

TEST(CsvLoader, ReadsPositionsRadiusAndEveryOtherColumnAsAttribute) {
  const Scene s = load_scene(kData + "/csv_mpm.csv");
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s.format(), "csv");
  EXPECT_NEAR(s.position(0).x, 0.5, 1e-7);
  EXPECT_NEAR(s.position(1).y, 0.5, 1e-7);
  EXPECT_NEAR(s.position(2).z, 0.3, 1e-7);
  EXPECT_FALSE(s.has_per_particle_radius());  // constant column folded into one radius
  EXPECT_FLOAT_EQ(s.global_radius(), 0.00390625f);
  ASSERT_EQ(s.attributes().size(), 4u);
  EXPECT_EQ(s.attributes()[0].name, "vel_mag");
  EXPECT_EQ(s.attributes()[3].name, "material");
  EXPECT_FLOAT_EQ(s.find_attribute("J")->values[1], 1.02f);
  EXPECT_FLOAT_EQ(s.find_attribute("material")->values[2], 2.f);
}

TEST(CsvLoader, ParaViewHeaderQuotedNamesDiameterAndTextColumn) {
  const Scene s = load_scene(kData + "/csv_paraview.csv");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_NEAR(s.position(0).x, 1.5, 1e-7);
  EXPECT_NEAR(s.position(0).z, 0.3, 1e-7);
  EXPECT_FLOAT_EQ(s.radius(0), 0.25f);  // diameter halved
  EXPECT_FLOAT_EQ(s.radius(1), 0.5f);
  ASSERT_EQ(s.attributes().size(), 1u);  // "label" is text: skipped with a note
  EXPECT_EQ(s.attributes()[0].name, "id");
  ASSERT_EQ(s.notes().size(), 1u);
  EXPECT_NE(s.notes()[0].find("'label' is not numeric"), std::string::npos);
}

TEST(CsvLoader, DelimitersCrlfBlankLinesAndEmptyAttributes) {
  const Scene semi = load_scene(write_temp_file("semi.csv", "x;y;z;t\r\n1;2;3;4\r\n\r\n5;6;7;\r\n"));
  ASSERT_EQ(semi.size(), 2u);
  EXPECT_NEAR(semi.position(1).y, 6.0, 1e-6);
  EXPECT_FLOAT_EQ(semi.find_attribute("t")->values[0], 4.f);
  EXPECT_TRUE(std::isnan(semi.find_attribute("t")->values[1]));  // empty attribute field is NaN

  const Scene spaces = load_scene(write_temp_file("spaces.txt", "# a comment\nX Y Z\n  1 2 3\n4\t5  6\n"));
  ASSERT_EQ(spaces.size(), 2u);
  EXPECT_NEAR(spaces.position(1).x, 4.0, 1e-6);
}

TEST(CsvLoader, NanAndInfAttributesAreKept) {
  const Scene s = load_scene(write_temp_file("nan.csv", "x,y,z,a\n0,0,0,nan\n1,0,0,inf\n2,0,0,-inf\n"));
  const auto& a = s.find_attribute("a")->values;
  EXPECT_TRUE(std::isnan(a[0]));
  EXPECT_TRUE(std::isinf(a[1]) && a[1] > 0);
  EXPECT_TRUE(std::isinf(a[2]) && a[2] < 0);
}

TEST(CsvLoader, NoRadiusColumnEstimatesOne) {
  const Scene s = load_scene(write_temp_file("lattice.csv", "x,y,z\n0,0,0\n1,0,0\n2,0,0\n3,0,0\n"));
  EXPECT_NEAR(s.global_radius(), 0.5, 1e-6);
  LoadOptions options;
  options.radius = 0.1;
  EXPECT_FLOAT_EQ(load_scene(write_temp_file("lattice.csv", "x,y,z\n0,0,0\n1,0,0\n"), options).global_radius(), 0.1f);
}

TEST(CsvLoader, FarOffsetMatchesUnshiftedScene) {
  const Scene near = load_scene(write_temp_file("near.csv", "x,y,z,r\n0,0,0,0.0004\n0.001,0,0,0.0004\n0.002,0.001,0,0.0004\n"));
  const Scene far = load_scene(write_temp_file(
      "far.csv", "x,y,z,r\n1000000,1000000,1000000,0.0004\n1000000.001,1000000,1000000,0.0004\n"
                 "1000000.002,1000000.001,1000000,0.0004\n"));
  for (std::size_t i = 0; i < 3; ++i) {
    const Vec3f d = far.local_position(i) - near.local_position(i);
    EXPECT_LT(max_component(Vec3f(std::abs(d.x), std::abs(d.y), std::abs(d.z))), 1e-9f) << i;
  }
  EXPECT_NEAR(far.position(2).x - 1e6, 0.002, 1e-9);
}

TEST(CsvLoader, BadInputNamesFileLineAndField) {
  expect_input_error([] { load_scene(write_temp_file("empty.csv", "")); }, {"empty.csv", "empty file"});
  expect_input_error([] { load_scene(write_temp_file("noz.csv", "x,y,w\n1,2,3\n")); },
                     {"noz.csv:1", "field 'z'", "missing column", "found: x, y, w"});
  expect_input_error([] { load_scene(write_temp_file("dup.csv", "x,y,z,x\n1,2,3,4\n")); }, {"dup.csv:1", "field 'x'", "twice"});
  expect_input_error([] { load_scene(write_temp_file("header-only.csv", "x,y,z\n")); }, {"header-only.csv", "no particles"});
  expect_input_error([] { load_scene(write_temp_file("word.csv", "x,y,z\n1,2,3\n1,abc,3\n")); },
                     {"word.csv:3", "field 'y'", "not a number: 'abc'"});
  expect_input_error([] { load_scene(write_temp_file("short.csv", "x,y,z,a\n1,2,3,4\n1,2,3\n")); },
                     {"short.csv:3", "expected 4 fields", "found 3"});
  expect_input_error([] { load_scene(write_temp_file("attr.csv", "x,y,z,a\n1,2,3,4\n1,2,3,x7\n")); },
                     {"attr.csv:3", "field 'a'", "'x7'"});
  expect_input_error([] { load_scene(write_temp_file("nanpos.csv", "x,y,z\n1,2,3\nnan,2,3\n")); },
                     {"nanpos.csv:3", "field 'x'", "position is nan"});
  expect_input_error([] { load_scene(write_temp_file("zero-r.csv", "x,y,z,radius\n1,2,3,0.5\n1,2,3,0\n")); },
                     {"zero-r.csv:3", "field 'radius'", "must be positive"});
  expect_input_error([] { load_scene(write_temp_file("empty-x.csv", "x,y,z\n,2,3\n")); }, {"empty-x.csv:2", "field 'x'"});
  LoadOptions few;
  few.max_particles = 1;
  expect_input_error([&] { load_scene(write_temp_file("many.csv", "x,y,z\n1,2,3\n4,5,6\n"), few); },
                     {"many.csv:3", "--max-particles 1"});
}

TEST(CsvLoader, DropInvalidDropsAndCounts) {
  LoadOptions options;
  options.drop_invalid = true;
  const Scene s = load_scene(write_temp_file("drop.csv", "x,y,z,radius\n0,0,0,1\ninf,0,0,1\n2,0,0,-1\n3,0,0,1\n"), options);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.source_id(1), 3u);
  EXPECT_NE(s.notes().back().find("dropped 2"), std::string::npos);
}

}  // namespace
}  // namespace vicinity
