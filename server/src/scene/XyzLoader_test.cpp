// Tests of the XYZ / extended XYZ loader (scene/XyzLoader.cpp) through load_scene: element radii,
// extra and named columns, multi-frame files, --radius, and the errors a broken file must give
// (file, line, field).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "base/InputError.h"
#include "scene/Loader.h"
#include "scene/TestFiles.h"

namespace vicinity {
namespace {

// Positions are float32 relative to a double origin; coordinates here are at most ~12 in magnitude.
constexpr double kPosTol = 1e-5;
constexpr double kRadiusTol = 1e-6;

using testing::load_error;
using testing::TempFile;
using testing::testdata;

void expect_position(const Scene& scene, std::size_t i, double x, double y, double z) {
  testing::expect_position(scene, i, x, y, z, kPosTol);
}

void expect_attribute(const Scene& scene, const std::string& name, const std::vector<float>& values) {
  const Attribute* a = scene.find_attribute(name);
  ASSERT_NE(a, nullptr) << "no attribute " << name;
  ASSERT_EQ(a->values.size(), values.size()) << "attribute " << name;
  for (std::size_t i = 0; i < values.size(); ++i) EXPECT_FLOAT_EQ(a->values[i], values[i]) << name << "[" << i << "]";
}

std::vector<std::string> attribute_names(const Scene& scene) {
  std::vector<std::string> names;
  for (const Attribute& a : scene.attributes()) names.push_back(a.name);
  return names;
}

bool has_note_containing(const Scene& scene, const std::string& text) {
  return std::any_of(scene.notes().begin(), scene.notes().end(),
                     [&](const std::string& n) { return n.find(text) != std::string::npos; });
}

// --- plain XYZ -----------------------------------------------------------------------------------

TEST(XyzLoader, PlainFileGetsVanDerWaalsRadiiFromTheElement) {
  const Scene scene = load_scene(testdata("xyz_water.xyz"));
  ASSERT_EQ(scene.size(), 3u);
  expect_position(scene, 0, 0.0, 0.0, 0.1173);
  expect_position(scene, 1, 0.0, 0.7572, -0.4692);
  expect_position(scene, 2, 0.0, -0.7572, -0.4692);
  ASSERT_TRUE(scene.has_per_particle_radius());
  EXPECT_NEAR(scene.radius(0), 1.52, kRadiusTol);  // O
  EXPECT_NEAR(scene.radius(1), 1.20, kRadiusTol);  // H
  EXPECT_NEAR(scene.radius(2), 1.20, kRadiusTol);
  EXPECT_TRUE(scene.attributes().empty());
  EXPECT_EQ(scene.format(), "xyz");
  EXPECT_TRUE(has_note_containing(scene, "van der Waals radius of each element"));
  EXPECT_FALSE(has_note_containing(scene, "estimated"));
  // Bounds are those of the spheres: O reaches 0.1173 + 1.52 in z, the H atoms 0.7572 + 1.20 in y.
  EXPECT_NEAR(scene.bounds().hi.z, 0.1173 + 1.52, kPosTol);
  EXPECT_NEAR(scene.bounds().lo.y, -0.7572 - 1.20, kPosTol);
}

TEST(XyzLoader, ElementSymbolsAreCaseInsensitiveAndAtomicNumbersWork) {
  const TempFile file("mixed.xyz",
                      "8\nsymbols and numbers\n"
                      "o 0 0 0\nH 1 0 0\nh 2 0 0\n8 3 0 0\n1 4 0 0\nC 5 0 0\nc 6 0 0\n6 7 0 0\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 8u);
  const double expected[8] = {1.52, 1.20, 1.20, 1.52, 1.20, 1.70, 1.70, 1.70};
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_NEAR(scene.radius(i), expected[i], kRadiusTol) << "atom " << i;
    expect_position(scene, i, static_cast<double>(i), 0, 0);
  }
}

TEST(XyzLoader, TwoLetterSymbolsInAnyCase) {
  const TempFile file("cl.xyz", "3\n\nCl 0 0 0\nCL 1 0 0\ncl 2 0 0\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 3u);
  // One element throughout: a single global radius.
  EXPECT_FALSE(scene.has_per_particle_radius());
  EXPECT_NEAR(scene.radius(0), 1.75, kRadiusTol);
  EXPECT_NEAR(scene.radius(2), 1.75, kRadiusTol);
}

TEST(XyzLoader, ExtraColumnsBecomeNumberedAttributes) {
  const TempFile file("extra.xyz", "3\ncharges and masses\nC 0 0 0 0.1 12.011\nO 1 0 0 -0.4 15.999\nH 2 0 0 0.3 1.008\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 3u);
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"column5", "column6"}));
  expect_attribute(scene, "column5", {0.1f, -0.4f, 0.3f});
  expect_attribute(scene, "column6", {12.011f, 15.999f, 1.008f});
  EXPECT_NEAR(scene.radius(0), 1.70, kRadiusTol);
  EXPECT_NEAR(scene.radius(1), 1.52, kRadiusTol);
  EXPECT_NEAR(scene.radius(2), 1.20, kRadiusTol);
  expect_position(scene, 2, 2, 0, 0);
}

TEST(XyzLoader, TabsAndCrlfAreAccepted) {
  const TempFile file("tabs.xyz", "2\r\ncomment\r\nO\t1.5\t2.5\t3.5\r\n  H   -1.0  0.5\t0.25  \r\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 2u);
  expect_position(scene, 0, 1.5, 2.5, 3.5);
  expect_position(scene, 1, -1.0, 0.5, 0.25);
  EXPECT_NEAR(scene.radius(0), 1.52, kRadiusTol);
  EXPECT_NEAR(scene.radius(1), 1.20, kRadiusTol);
}

// --- extended XYZ --------------------------------------------------------------------------------

TEST(XyzLoader, ExtendedXyzPropertiesNameTheColumns) {
  const Scene scene = load_scene(testdata("xyz_extended.extxyz"));
  ASSERT_EQ(scene.size(), 2u);
  EXPECT_EQ(scene.format(), "extended xyz");
  expect_position(scene, 0, 1.0, 2.0, 3.0);
  expect_position(scene, 1, 4.0, 5.0, 6.0);
  // The radius column wins over the element (Fe has no van der Waals radius in the table).
  ASSERT_TRUE(scene.has_per_particle_radius());
  EXPECT_NEAR(scene.radius(0), 1.28, kRadiusTol);
  EXPECT_NEAR(scene.radius(1), 1.26, kRadiusTol);
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"vel_0", "vel_1", "vel_2", "Z"}));
  expect_attribute(scene, "vel_0", {0.1f, -0.1f});
  expect_attribute(scene, "vel_1", {0.2f, -0.2f});
  expect_attribute(scene, "vel_2", {0.3f, -0.3f});
  expect_attribute(scene, "Z", {29, 26});
  for (const char* name : {"species", "pos", "pos_0", "radius", "vel"}) EXPECT_EQ(scene.find_attribute(name), nullptr) << name;
  EXPECT_FALSE(has_note_containing(scene, "van der Waals"));
}

TEST(XyzLoader, ExtendedXyzWithoutRadiusUsesTheSpecies) {
  const TempFile file("species.extxyz",
                      "3\nProperties=pos:R:3:species:S:1:forces:R:3 energy=-3.0\n"
                      "0.0 0.0 0.0 O 0.5 0.0 0.0\n"
                      "0.96 0.0 0.0 H -0.25 0.1 0.0\n"
                      "-0.24 0.93 0.0 H -0.25 -0.1 0.0\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 3u);
  expect_position(scene, 1, 0.96, 0.0, 0.0);
  expect_position(scene, 2, -0.24, 0.93, 0.0);
  EXPECT_NEAR(scene.radius(0), 1.52, kRadiusTol);
  EXPECT_NEAR(scene.radius(1), 1.20, kRadiusTol);
  EXPECT_NEAR(scene.radius(2), 1.20, kRadiusTol);
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"forces_0", "forces_1", "forces_2"}));
  expect_attribute(scene, "forces_0", {0.5f, -0.25f, -0.25f});
  expect_attribute(scene, "forces_1", {0.0f, 0.1f, -0.1f});
  EXPECT_TRUE(has_note_containing(scene, "van der Waals"));
}

TEST(XyzLoader, ExtendedXyzWithoutSpeciesOrRadiusEstimatesOne) {
  // Neighbours 2 apart: half the mean nearest-neighbour distance is 1.
  const TempFile file("pos_only.extxyz", "3\nProperties=pos:R:3:mass:R:1\n0 0 0 1\n2 0 0 2\n4 0 0 3\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 3u);
  EXPECT_FALSE(scene.has_per_particle_radius());
  EXPECT_NEAR(scene.radius(0), 1.0, kRadiusTol);
  EXPECT_TRUE(has_note_containing(scene, "estimated"));
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"mass"}));
  expect_attribute(scene, "mass", {1, 2, 3});
}

TEST(XyzLoader, ExtendedXyzStringColumnsAreNotAttributes) {
  const TempFile file("strings.extxyz",
                      "2\nProperties=species:S:1:pos:R:3:tag:S:1:charge:R:1\nO 0 0 0 water -0.8\nH 1 0 0 water 0.4\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 2u);
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"charge"}));
  expect_attribute(scene, "charge", {-0.8f, 0.4f});
  expect_position(scene, 1, 1, 0, 0);
}

TEST(XyzLoader, ExtendedXyzLogicalColumnsBecomeZeroOrOne) {
  // ASE writes logical (L) columns as T / F.
  const TempFile file("logical.extxyz",
                      "3\nProperties=species:S:1:pos:R:3:move_mask:L:1 pbc=\"F F F\"\n"
                      "C 0 0 0 T\nC 1 0 0 F\nC 2 0 0 True\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 3u);
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"move_mask"}));
  expect_attribute(scene, "move_mask", {1, 0, 1});
  EXPECT_NEAR(scene.radius(1), 1.70, kRadiusTol);
  expect_position(scene, 2, 2, 0, 0);

  const TempFile bad("bad_logical.extxyz", "1\nProperties=species:S:1:pos:R:3:fixed:L:1\nC 0 0 0 maybe\n");
  const std::string error = load_error(bad.path());
  EXPECT_NE(error.find(bad.path() + ":3: field 'fixed': not a number: 'maybe'"), std::string::npos) << error;
}

TEST(XyzLoader, PlainXyzExtraColumnsAreNotReadAsLogical) {
  const TempFile file("plain_t.xyz", "1\n\nC 0 0 0 T\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":3: field 'column5': not a number: 'T'"), std::string::npos) << error;
}

TEST(XyzLoader, ExtendedXyzRadiusColumnIsValidated) {
  const TempFile file("rneg.extxyz", "2\nProperties=species:S:1:pos:R:3:radius:R:1\nC 0 0 0 1.0\nC 1 0 0 -2\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":4: field 'radius': radius must be positive, got -2"), std::string::npos) << error;

  const TempFile text("rtext.extxyz", "1\nProperties=species:S:1:pos:R:3:radius:R:1\nC 0 0 0 big\n");
  const std::string error2 = load_error(text.path());
  EXPECT_NE(error2.find(text.path() + ":3: field 'radius': not a number: 'big'"), std::string::npos) << error2;
}

TEST(XyzLoader, ExtendedXyzQuotedPropertiesValue) {
  // Extended XYZ allows any value to be quoted.
  const TempFile file("quoted.extxyz",
                      "2\nLattice=\"5 0 0 0 5 0 0 0 5\" Properties=\"species:S:1:pos:R:3:q:R:1\" pbc=\"T T T\"\n"
                      "O 0 0 0 -0.8\nH 1 0 0 0.4\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 2u);
  EXPECT_EQ(scene.format(), "extended xyz");
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"q"}));
  expect_attribute(scene, "q", {-0.8f, 0.4f});
  EXPECT_NEAR(scene.radius(0), 1.52, kRadiusTol);
  EXPECT_NEAR(scene.radius(1), 1.20, kRadiusTol);
  expect_position(scene, 1, 1, 0, 0);
}

TEST(XyzLoader, ExtendedXyzBadPropertiesAreErrors) {
  const TempFile pairs("pairs.extxyz", "1\nProperties=species:S:1:pos:R\nC 0 0 0\n");
  const std::string error = load_error(pairs.path());
  EXPECT_NE(error.find(pairs.path() + ":2: field 'Properties': Properties= must be name:type:count triples"),
            std::string::npos)
      << error;

  const TempFile no_pos("nopos.extxyz", "1\nProperties=species:S:1:coords:R:3\nC 0 0 0\n");
  const std::string error2 = load_error(no_pos.path());
  EXPECT_NE(error2.find(no_pos.path() + ":2: field 'Properties': Properties= has no pos:R:3 column"), std::string::npos)
      << error2;

  const TempFile bad_count("count.extxyz", "1\nProperties=species:S:1:pos:R:three\nC 0 0 0\n");
  const std::string error3 = load_error(bad_count.path());
  EXPECT_NE(error3.find(bad_count.path() + ":2: field 'Properties': bad column count for 'pos'"), std::string::npos)
      << error3;
}

TEST(XyzLoader, ExtendedXyzLineMustMatchThePropertiesWidth) {
  const TempFile file("width.extxyz", "2\nProperties=species:S:1:pos:R:3:vel:R:3\nC 0 0 0 1 2 3\nC 1 0 0 1 2\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":4: expected 7 columns, found 6"), std::string::npos) << error;
}

// --- frames and options --------------------------------------------------------------------------

TEST(XyzLoader, MultiFrameFileLoadsOnlyTheFirstFrame) {
  const Scene scene = load_scene(testdata("xyz_multiframe.xyz"));
  ASSERT_EQ(scene.size(), 2u);
  expect_position(scene, 0, 0.0, 0.0, 0.0);
  expect_position(scene, 1, 1.2, 0.0, 0.0);
  EXPECT_NEAR(scene.radius(0), 1.70, kRadiusTol);  // C
  EXPECT_NEAR(scene.radius(1), 1.52, kRadiusTol);  // O
}

TEST(XyzLoader, RadiusOptionOverridesElementRadii) {
  LoadOptions options;
  options.radius = 0.5;
  const Scene scene = load_scene(testdata("xyz_water.xyz"), options);
  ASSERT_EQ(scene.size(), 3u);
  EXPECT_FALSE(scene.has_per_particle_radius());
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(scene.radius(i), 0.5, kRadiusTol) << i;
  EXPECT_FALSE(has_note_containing(scene, "van der Waals"));
  expect_position(scene, 1, 0.0, 0.7572, -0.4692);
}

TEST(XyzLoader, RadiusOptionOverridesTheRadiusColumn) {
  LoadOptions options;
  options.radius = 2.0;
  const Scene scene = load_scene(testdata("xyz_extended.extxyz"), options);
  ASSERT_EQ(scene.size(), 2u);
  EXPECT_FALSE(scene.has_per_particle_radius());
  EXPECT_NEAR(scene.radius(0), 2.0, kRadiusTol);
  EXPECT_NEAR(scene.radius(1), 2.0, kRadiusTol);
  EXPECT_TRUE(has_note_containing(scene, "replaced by --radius"));
}

TEST(XyzLoader, UnknownElementNamesLineAndFieldAndSuggestsRadius) {
  const TempFile file("unknown.xyz", "3\n\nO 0 0 0\nXx 1 0 0\nH 2 0 0\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":4: field 'element': no van der Waals radius known for 'Xx'"), std::string::npos)
      << error;
  EXPECT_NE(error.find("--radius"), std::string::npos) << error;

  // An atomic number outside the table, likewise.
  const TempFile number("number.xyz", "1\n\n26 0 0 0\n");
  const std::string error2 = load_error(number.path());
  EXPECT_NE(error2.find(number.path() + ":3: field 'element': no van der Waals radius known for '26'"),
            std::string::npos)
      << error2;
}

TEST(XyzLoader, UnknownElementLoadsWithRadiusOption) {
  const TempFile file("unknown_ok.xyz", "2\n\nXx 0 0 0\nFe 1 2 3\n");
  LoadOptions options;
  options.radius = 1.1;
  const Scene scene = load_scene(file.path(), options);
  ASSERT_EQ(scene.size(), 2u);
  EXPECT_NEAR(scene.radius(0), 1.1, kRadiusTol);
  expect_position(scene, 1, 1, 2, 3);
}

TEST(XyzLoader, TimestepOptionIsAnError) {
  LoadOptions options;
  options.timestep = 0;
  const std::string path = testdata("xyz_multiframe.xyz");
  const std::string error = load_error(path, options);
  EXPECT_NE(error.find(path + ": --timestep applies to LAMMPS dumps"), std::string::npos) << error;
}

// --- bad input -----------------------------------------------------------------------------------

TEST(XyzLoader, CountLineThatIsNotAnIntegerIsAnError) {
  const TempFile file("count.xyz", "three\ncomment\nO 0 0 0\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":1: field 'count': the first line of an XYZ file must be the atom count, found "
                                     "'three'"),
            std::string::npos)
      << error;

  const TempFile fraction("fraction.xyz", "2.5\ncomment\nO 0 0 0\n");
  EXPECT_NE(load_error(fraction.path()).find(fraction.path() + ":1: field 'count'"), std::string::npos);

  const TempFile negative("negative.xyz", "-1\ncomment\n");
  EXPECT_NE(load_error(negative.path()).find(negative.path() + ":1: field 'count'"), std::string::npos);
}

TEST(XyzLoader, FewerAtomLinesThanTheCountIsAnError) {
  const TempFile file("short.xyz", "3\ncomment\nO 0 0 0\nH 1 0 0\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":5: file ends after 2 of the 3 atoms in line 1"), std::string::npos) << error;
}

TEST(XyzLoader, FileEndingBeforeTheCommentOrEmptyIsAnError) {
  const TempFile no_comment("nocomment.xyz", "1\n");
  const std::string error = load_error(no_comment.path());
  EXPECT_NE(error.find(no_comment.path() + ":2: file ends before the comment line"), std::string::npos) << error;

  const TempFile empty("empty.xyz", "");
  const std::string error2 = load_error(empty.path());
  EXPECT_NE(error2.find(empty.path() + ": empty file"), std::string::npos) << error2;
}

TEST(XyzLoader, ZeroCountIsAnError) {
  const TempFile file("zero.xyz", "0\nnothing here\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ": no particles"), std::string::npos) << error;
}

TEST(XyzLoader, NonNumericCoordinateNamesLineAndField) {
  const TempFile y("y.xyz", "2\n\nO 0 0 0\nH 0 abc 0\n");
  const std::string error = load_error(y.path());
  EXPECT_NE(error.find(y.path() + ":4: field 'y': not a number: 'abc'"), std::string::npos) << error;

  const TempFile x("x.xyz", "1\n\nO 1,5 0 0\n");
  const std::string error2 = load_error(x.path());
  EXPECT_NE(error2.find(x.path() + ":3: field 'x': not a number: '1,5'"), std::string::npos) << error2;

  const TempFile z("z.xyz", "1\n\nO 0 0 --1\n");
  const std::string error3 = load_error(z.path());
  EXPECT_NE(error3.find(z.path() + ":3: field 'z': not a number: '--1'"), std::string::npos) << error3;
}

TEST(XyzLoader, NonNumericExtraColumnNamesItsAttribute) {
  const TempFile file("extra_text.xyz", "1\n\nO 0 0 0 0.5 oops\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":3: field 'column6': not a number: 'oops'"), std::string::npos) << error;
}

TEST(XyzLoader, ColumnCountMustStayTheSame) {
  const TempFile file("width.xyz", "2\n\nO 0 0 0\nH 1 0 0 0.5\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":4: expected 4 columns, found 5"), std::string::npos) << error;

  const TempFile narrow("narrow.xyz", "1\n\nO 0 0\n");
  const std::string error2 = load_error(narrow.path());
  EXPECT_NE(error2.find(narrow.path() + ":3: expected 'element x y z', found 'O 0 0'"), std::string::npos) << error2;
}

TEST(XyzLoader, NanCoordinateIsRejectedOrDropped) {
  const TempFile file("nan.xyz", "3\n\nO 0 0 0\nH nan 0 0\nH 2 0 0\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":4: field 'x': position is nan"), std::string::npos) << error;

  LoadOptions options;
  options.drop_invalid = true;
  const Scene scene = load_scene(file.path(), options);
  ASSERT_EQ(scene.size(), 2u);
  EXPECT_EQ(scene.source_id(0), 0u);
  EXPECT_EQ(scene.source_id(1), 2u);
  expect_position(scene, 1, 2, 0, 0);
  EXPECT_NEAR(scene.radius(1), 1.20, kRadiusTol);
  EXPECT_TRUE(has_note_containing(scene, "dropped 1 invalid particle(s) of 3"));
}

TEST(XyzLoader, MoreThanMaxParticlesIsRejected) {
  const TempFile file("max.xyz", "3\n\nO 0 0 0\nH 1 0 0\nH 2 0 0\n");
  LoadOptions options;
  options.max_particles = 2;
  const std::string error = load_error(file.path(), options);
  EXPECT_NE(error.find(file.path() + ":1: declares 3 particles, more than --max-particles 2"), std::string::npos)
      << error;
  options.max_particles = 3;
  EXPECT_EQ(load_scene(file.path(), options).size(), 3u);
}

TEST(XyzLoader, FormatIsDetectedFromTheExtension) {
  const TempFile plain("a.XYZ", "1\n\nC 1 2 3\n");
  EXPECT_EQ(detect_format(plain.path()), Format::Xyz);
  const TempFile extended("b.extxyz", "1\nProperties=species:S:1:pos:R:3\nC 1 2 3\n");
  EXPECT_EQ(detect_format(extended.path()), Format::Xyz);
  const Scene scene = load_scene(extended.path());
  ASSERT_EQ(scene.size(), 1u);
  expect_position(scene, 0, 1, 2, 3);
  EXPECT_NEAR(scene.radius(0), 1.70, kRadiusTol);
}

}  // namespace
}  // namespace vicinity
