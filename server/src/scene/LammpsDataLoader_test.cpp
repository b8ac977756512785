// Tests of the LAMMPS data file loader (scene/LammpsDataLoader.cpp) through load_scene: one
// hand-written write_data-style fixture per atom style, the box and tilt, image flags and
// --unwrap, radii from masses, skipped sections, style inference and every bad-input message.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "base/InputError.h"
#include "scene/ElementMasses.h"
#include "scene/LammpsAtomStyles.h"
#include "scene/Loader.h"
#include "scene/TestFiles.h"

namespace vicinity {
namespace {

constexpr double kPosTol = 1e-5;  // coordinates below are at most ~20: float32 steps of ~2e-6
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
  EXPECT_EQ(a->values, values) << "attribute " << name;
}

std::vector<std::string> attribute_names(const Scene& scene) {
  std::vector<std::string> names;
  for (const Attribute& a : scene.attributes()) names.push_back(a.name);
  return names;
}

std::vector<std::uint32_t> ids(const Scene& scene) {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < scene.size(); ++i) out.push_back(scene.source_id(i));
  return out;
}

bool has_note(const Scene& scene, const std::string& text) {
  return std::any_of(scene.notes().begin(), scene.notes().end(),
                     [&](const std::string& n) { return n.find(text) != std::string::npos; });
}

// A minimal data file: `header` lines after the title, then "Atoms<style_comment>" and `atoms`.
std::string data_file(const std::string& header, const std::string& style_comment, const std::string& atoms,
                      const std::string& after = "") {
  return "LAMMPS data file via write_data, version 2 Aug 2023, timestep = 0, units = real\n\n" + header +
         "\nAtoms" + style_comment + "\n\n" + atoms + after;
}

const std::string kBox = "2 atoms\n1 atom types\n0 10 xlo xhi\n0 10 ylo yhi\n0 10 zlo zhi\n";  // lines 3-7

// --- one fixture per atom style ------------------------------------------------------------------

TEST(LammpsDataLoader, FullStyleWithTriclinicBoxImageFlagsAndSkippedSections) {
  const Scene scene = load_scene(testdata("lammps_data_full_triclinic.data"));
  ASSERT_EQ(scene.size(), 6u);
  EXPECT_EQ(scene.format(), "lammps data (atom style full)");
  expect_position(scene, 0, 11.0, 5.0, 5.0);  // file order, not id order
  expect_position(scene, 1, 1.0, 2.0, 3.0);
  expect_position(scene, 4, 11.8, 5.0, 5.0);  // wrapped: --unwrap not given
  EXPECT_EQ(ids(scene), (std::vector<std::uint32_t>{4, 1, 2, 3, 5, 6}));
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"id", "mol", "type", "q", "ix", "iy", "iz"}));
  expect_attribute(scene, "mol", {2, 1, 1, 1, 2, 2});
  expect_attribute(scene, "type", {1, 1, 2, 2, 2, 2});
  expect_attribute(scene, "q", {-0.8476f, -0.8476f, 0.4238f, 0.4238f, 0.4238f, 0.4238f});
  expect_attribute(scene, "ix", {-1, 0, 0, 0, -1, 0});
  expect_attribute(scene, "iz", {0, 0, 0, 0, 1, 0});
  // Masses 15.9994 and 1.008 are O and H: Bondi's 1.52 and 1.20.
  ASSERT_TRUE(scene.has_per_particle_radius());
  EXPECT_NEAR(scene.radius(0), 1.52, kRadiusTol);
  EXPECT_NEAR(scene.radius(2), 1.20, kRadiusTol);
  EXPECT_TRUE(has_note(scene, "(1 O, 2 H)"));
  EXPECT_TRUE(has_note(scene, "timestep 1000 (from the title line)"));
  EXPECT_TRUE(has_note(scene, "sections skipped: Pair Coeffs, Bond Coeffs, Angle Coeffs, Velocities, Bonds, Angles"));
  ASSERT_TRUE(scene.box().has_value());
  const SimulationBox& box = *scene.box();
  EXPECT_EQ(box.origin, Vec3d(0, -1, 0));
  EXPECT_EQ(box.a, Vec3d(12.5, 0, 0));
  EXPECT_EQ(box.b, Vec3d(2.5, 12, 0));
  EXPECT_EQ(box.c, Vec3d(0, -1, 10));
}

TEST(LammpsDataLoader, UnwrapAddsImageFlagsTimesTheTriclinicCellVectors) {
  LoadOptions options;
  options.unwrap = true;
  const Scene scene = load_scene(testdata("lammps_data_full_triclinic.data"), options);
  expect_position(scene, 0, 11.0 - 12.5, 5.0, 5.0);         // image (-1, 0, 0): - a
  expect_position(scene, 4, 11.8 - 12.5, 5.0 - 1, 5.0 + 10);  // image (-1, 0, 1): - a + c
  expect_position(scene, 5, 10.7 + 2.5, 5.9 + 12, 5.0);     // image (0, 1, 0): + b
  expect_position(scene, 1, 1.0, 2.0, 3.0);
  EXPECT_TRUE(has_note(scene, "positions unwrapped by the image flags (--unwrap)"));
}

TEST(LammpsDataLoader, SphereStyleDiameterBecomesTheRadius) {
  const Scene scene = load_scene(testdata("lammps_data_sphere.data"));
  ASSERT_EQ(scene.size(), 3u);
  EXPECT_EQ(scene.format(), "lammps data (atom style sphere)");
  ASSERT_TRUE(scene.has_per_particle_radius());
  EXPECT_NEAR(scene.radius(0), 0.05, kRadiusTol);
  EXPECT_NEAR(scene.radius(1), 0.1, kRadiusTol);
  EXPECT_NEAR(scene.radius(2), 0.025, kRadiusTol);
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"id", "type", "density", "ix", "iy", "iz"}));
  expect_attribute(scene, "density", {2500, 2500, 2600});
  expect_position(scene, 2, 0.9, 0.9, 0.9);
}

TEST(LammpsDataLoader, AtomicStyleInLjUnitsEstimatesTheRadiusAndKeepsAtomIds) {
  const Scene scene = load_scene(testdata("lammps_data_atomic_lj.data"));
  ASSERT_EQ(scene.size(), 4u);
  EXPECT_EQ(ids(scene), (std::vector<std::uint32_t>{3, 1, 4, 2}));
  EXPECT_FALSE(scene.has_per_particle_radius());
  EXPECT_TRUE(has_note(scene, "units lj: elements are not guessed from masses"));
  EXPECT_TRUE(has_note(scene, "no radius in the file: estimated"));
  // The four atoms are an fcc cell's face: nearest neighbours 0.84 * sqrt(2) apart.
  EXPECT_NEAR(scene.global_radius(), 0.5 * 0.84 * std::sqrt(2.0), 1e-5);
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"id", "type", "ix", "iy", "iz"}));
}

TEST(LammpsDataLoader, ChargeStyleInMetalUnitsGuessesNaAndCl) {
  const Scene scene = load_scene(testdata("lammps_data_charge.data"));
  ASSERT_EQ(scene.size(), 4u);
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"id", "type", "q"}));
  expect_attribute(scene, "q", {1, -1, 1, -1});
  EXPECT_NEAR(scene.radius(0), 2.27, kRadiusTol);
  EXPECT_NEAR(scene.radius(1), 1.75, kRadiusTol);
  expect_position(scene, 2, 2.82, 2.82, 0);
}

TEST(LammpsDataLoader, MolecularStyleWithMassesAfterAtomsReadsAtomsInASecondPass) {
  const Scene scene = load_scene(testdata("lammps_data_molecular_masses_last.data"));
  ASSERT_EQ(scene.size(), 3u);
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"id", "mol", "type"}));
  expect_attribute(scene, "mol", {7, 7, 7});
  EXPECT_NEAR(scene.radius(0), 1.70, kRadiusTol);
  EXPECT_NEAR(scene.radius(1), 1.20, kRadiusTol);
  expect_position(scene, 2, -0.36, 1.03, 0);
  EXPECT_TRUE(has_note(scene, "sections skipped: Bonds"));
}

TEST(LammpsDataLoader, MassesAfterAtomsStillNameTheRightLineOnError) {
  std::string text = "LAMMPS data file via write_data, units = real\n\n3 atoms\n2 atom types\n\nAtoms # molecular\n\n"
                     "1 7 1 0 0 0\n2 7 2 1.09 zero 0\n3 7 2 0 0 0\n\nMasses\n\n1 12.011\n2 1.008\n";
  const TempFile f("masses-last.data", text);
  EXPECT_EQ(load_error(f.path()), f.path() + ":9: field 'y': not a number: 'zero'");
}

TEST(LammpsDataLoader, BondStyleWithTypeLabelsInMassesAndAtoms) {
  const Scene scene = load_scene(testdata("lammps_data_bond_type_labels.data"));
  ASSERT_EQ(scene.size(), 2u);
  expect_attribute(scene, "type", {1, 2});
  EXPECT_NEAR(scene.radius(0), 1.70, kRadiusTol);  // C
  EXPECT_NEAR(scene.radius(1), 1.55, kRadiusTol);  // N
  expect_position(scene, 1, 2.2, 1, 1);
}

TEST(LammpsDataLoader, EveryStyleLoadsFromAGeneratedFile) {
  for (const AtomStyle& style : supported_atom_styles()) {
    std::string atoms;
    for (int i = 1; i <= 2; ++i) {
      std::string line;
      for (std::string_view column : style.columns) {
        std::string v = "0.5";
        if (column == "id") v = std::to_string(i);
        else if (column == "type" || column == "mol") v = "1";
        else if (column == "x") v = std::to_string(i * 2);
        line += (line.empty() ? "" : " ") + v;
      }
      atoms += line + "\n";
    }
    const TempFile f("gen.data", data_file(kBox + "\nMasses\n\n1 12.011\n", " # " + std::string(style.name), atoms));
    const Scene scene = load_scene(f.path());
    ASSERT_EQ(scene.size(), 2u) << style.name;
    expect_position(scene, 1, 4, 0.5, 0.5);
    EXPECT_NEAR(scene.radius(0), style.column("diameter") >= 0 ? 0.25 : 1.70, kRadiusTol) << style.name;
  }
}

// --- the style without a comment -----------------------------------------------------------------

TEST(LammpsDataLoader, FiveOrEightColumnsWithoutACommentAreAtomic) {
  for (const std::string atoms : {"1 1 0 0 0\n2 1 3 0 0\n", "1 1 0 0 0 0 0 0\n2 1 3 0 0 1 0 0\n"}) {
    const TempFile f("plain.data", data_file(kBox, "", atoms));
    const Scene scene = load_scene(f.path());
    ASSERT_EQ(scene.size(), 2u);
    EXPECT_TRUE(has_note(scene, "atom style atomic, inferred from"));
  }
}

TEST(LammpsDataLoader, AmbiguousColumnCountIsRefusedNamingSectionAndLine) {
  const TempFile six("six.data", data_file(kBox, "", "1 1 1 0 0 0\n2 1 1 3 0 0\n"));
  EXPECT_EQ(load_error(six.path()),
            six.path() + ":11: field 'Atoms': 6 columns and no 'Atoms # style' comment: the style could be charge, "
                         "molecular, bond, angle; name it with --atom-style");
  const TempFile seven("seven.data", data_file(kBox, "", "1 1 1 0 0 0 0\n2 1 1 3 0 0 0\n"));
  EXPECT_NE(load_error(seven.path()).find("the style could be full, sphere"), std::string::npos);
  const TempFile four("four.data", data_file(kBox, "", "1 1 0 0\n2 1 3 0\n"));
  EXPECT_NE(load_error(four.path()).find(":11: field 'Atoms': 4 columns and no 'Atoms # style' comment: no supported style"),
            std::string::npos);
}

TEST(LammpsDataLoader, AtomStyleOptionResolvesTheAmbiguity) {
  const TempFile f("six.data", data_file("2 atoms\n2 atom types\n", "", "1 1 2 0 0 0\n2 2 1 3 0 0\n"));
  LoadOptions options;
  options.atom_style = "charge";
  const Scene charge = load_scene(f.path(), options);
  expect_attribute(charge, "type", {1, 2});
  expect_attribute(charge, "q", {2, 1});
  options.atom_style = "molecular";
  const Scene molecular = load_scene(f.path(), options);
  expect_attribute(molecular, "mol", {1, 2});
  expect_attribute(molecular, "type", {2, 1});
  options.atom_style = "ellipsoid";
  EXPECT_EQ(load_error(f.path(), options),
            "--atom-style 'ellipsoid' is not one of atomic, charge, molecular, bond, angle, full, sphere, dipole");
}

// --- detection -----------------------------------------------------------------------------------

TEST(LammpsDataLoader, DetectedByExtensionPrefixOrTitle) {
  const std::string text = data_file(kBox, " # atomic", "1 1 0 0 0\n2 1 3 0 0\n");
  const TempFile data("water.data", text), lmp("water.lmp", text), prefixed("data.water", text), titled("water", text);
  EXPECT_EQ(detect_format(data.path()), Format::LammpsData);
  EXPECT_EQ(detect_format(lmp.path()), Format::LammpsData);
  EXPECT_EQ(detect_format(prefixed.path()), Format::LammpsData);
  EXPECT_EQ(detect_format(titled.path()), Format::LammpsData);
  EXPECT_EQ(format_from_name("lammps-data"), Format::LammpsData);
  EXPECT_EQ(load_scene(titled.path()).size(), 2u);
}

// --- radii ---------------------------------------------------------------------------------------

TEST(LammpsDataLoader, AMassWithoutAnElementFallsBackToTheEstimateWithANote) {
  const TempFile f("odd-mass.data", data_file("2 atoms\n2 atom types\n\nMasses\n\n1 12.011\n2 7.5\n", " # atomic",
                                              "1 1 0 0 0\n2 2 3 0 0\n"));
  const Scene scene = load_scene(f.path());
  EXPECT_FALSE(scene.has_per_particle_radius());
  EXPECT_TRUE(has_note(scene, "no radius from masses for type(s) 2 (mass 7.5, no element)"));
  EXPECT_TRUE(has_note(scene, "no radius in the file: estimated"));
}

TEST(LammpsDataLoader, RadiusOptionOverridesMassesAndDiameters) {
  LoadOptions options;
  options.radius = 0.3;
  const Scene full = load_scene(testdata("lammps_data_full_triclinic.data"), options);
  EXPECT_FALSE(full.has_per_particle_radius());
  EXPECT_FLOAT_EQ(full.global_radius(), 0.3f);
  EXPECT_FLOAT_EQ(load_scene(testdata("lammps_data_sphere.data"), options).radius(1), 0.3f);
}

TEST(ElementMasses, NearestStandardWeightWithinHalfAPercent) {
  EXPECT_EQ(element_from_mass(15.9994)->symbol, "O");
  EXPECT_EQ(element_from_mass(12.0)->symbol, "C");
  EXPECT_EQ(element_from_mass(196.97)->symbol, "Au");
  EXPECT_EQ(element_from_mass(40.0)->symbol, "Ar");  // nearer Ar (39.948) than Ca (40.078)
  EXPECT_FALSE(element_from_mass(1.0));               // Lennard-Jones, not hydrogen (1.008)
  EXPECT_FALSE(element_from_mass(7.5));
  EXPECT_FALSE(element_from_mass(-1.0));
}

TEST(LammpsDataLoader, ZeroDiameterIsAnInvalidRadiusThatDropInvalidDrops) {
  const std::string text = data_file(kBox, " # sphere", "1 1 0.2 1 0 0 0\n2 1 0 1 3 0 0\n");
  const TempFile f("zero.data", text);
  EXPECT_EQ(load_error(f.path()), f.path() + ":12: field 'diameter': radius must be positive, got 0 "
                                              "(use --drop-invalid to drop such particles)");
  LoadOptions options;
  options.drop_invalid = true;
  const Scene scene = load_scene(f.path(), options);
  ASSERT_EQ(scene.size(), 1u);
  EXPECT_EQ(scene.source_id(0), 1u);
}

// --- bad input: every message --------------------------------------------------------------------

struct BadCase {
  const char* name;
  std::string text;
  std::string expected;  // after "PATH"
};

TEST(LammpsDataLoader, BadInputMessagesNameFileLineAndField) {
  const std::string ok_atoms = "1 1 0 0 0\n2 1 3 0 0\n";
  const std::vector<BadCase> cases = {
      {"empty", "", ": empty file"},
      {"no-atoms-section", "title\n\n2 atoms\n\nVelocities\n\n1 0 0 0\n", ": no Atoms section (is this a LAMMPS data file?)"},
      {"unknown-section", "title\n\n2 atoms\nAtomz\n", ":4: unknown section 'Atomz' (expected a header line or a section such as Atoms)"},
      {"bad-header", "title\n\n2 atoms\n1.5.3 things\n", ":4: expected a header line such as '100 atoms', found '1.5.3 things'"},
      {"negative-count", "title\n\n-2 atoms\n", ":3: field 'atoms': expected a count, found '-2'"},
      {"bad-bounds", "title\n\n0 ten xlo xhi\n", ":3: field 'xlo xhi': expected two finite bounds, found '0 ten xlo xhi'"},
      {"inverted-bounds", "title\n\n5 1 ylo yhi\n", ":3: field 'ylo yhi': the upper bound must be above the lower one"},
      {"bad-tilt", "title\n\n1 nan 0 xy xz yz\n", ":3: field 'xy xz yz': expected three finite tilt factors, found '1 nan 0 xy xz yz'"},
      {"general-triclinic", "title\n\n1 0 0 avec\n", ":3: field 'avec': general triclinic boxes are not supported; write the file with a "
                                                     "restricted triclinic box (xlo xhi, ylo yhi, zlo zhi, xy xz yz)"},
      {"no-atoms-count", "title\n\n1 atom types\n\nAtoms # atomic\n\n1 1 0 0 0\n", ":5: field 'Atoms': the header declares no 'N atoms'"},
      {"unsupported-style", data_file(kBox, " # ellipsoid", ok_atoms),
       ":9: field 'atom style': atom style 'ellipsoid' (from 'Atoms # ellipsoid') is not supported; supported: atomic, "
       "charge, molecular, bond, angle, full, sphere, dipole"},
      {"wrong-columns", data_file(kBox, " # atomic", "1 1 0 0 0\n2 1 3 0\n"),
       ":12: expected 5 columns (atom style atomic, plus optionally 3 image flags), found 4"},
      {"not-a-number", data_file(kBox, " # atomic", "1 1 0 0 0\n2 1 3 0 zz\n"), ":12: field 'z': not a number: 'zz'"},
      {"bad-id", data_file(kBox, " # atomic", "0 1 0 0 0\n2 1 3 0 0\n"), ":11: field 'id': expected an atom id in 1..4294967295, found '0'"},
      {"type-beyond", data_file(kBox, " # atomic", "1 1 0 0 0\n2 3 3 0 0\n"),
       ":12: field 'type': type 3 is outside 1..1 (the header's atom types)"},
      {"type-label-unknown", data_file(kBox, " # atomic", "1 C 0 0 0\n2 1 3 0 0\n"),
       ":11: field 'type': not a type number or a label of Atom Type Labels: 'C'"},
      {"bad-image", data_file(kBox, " # atomic", "1 1 0 0 0 0 0.5 0\n2 1 3 0 0\n"),
       ":11: field 'iy': expected an image flag (an integer), found '0.5'"},
      {"truncated", data_file(kBox, " # atomic", "1 1 0 0 0\n"), ":11: field 'Atoms': file ends inside Atoms after 1 of 2 records"},
      {"blank-inside", data_file(kBox, " # atomic", "1 1 0 0 0\n\n2 1 3 0 0\n"),
       ":12: field 'Atoms': blank line inside Atoms after 1 of 2 records"},
      {"no-records", data_file(kBox, " # atomic", ""), ":10: field 'Atoms': file ends before the records of Atoms (2 declared)"},
      {"extra-records", data_file(kBox, " # atomic", ok_atoms + "3 1 6 0 0\n"),
       ":13: more records in Atoms than the header declares; found '3 1 6 0 0'"},
      {"second-atoms", data_file(kBox, " # atomic", ok_atoms + "\nAtoms # atomic\n\n" + ok_atoms), ":14: field 'Atoms': a second Atoms section"},
      {"zero-atoms", data_file("0 atoms\n", " # atomic", ""), ": no particles (the header says 0 atoms)"},
      {"masses-without-types", "title\n\n2 atoms\n\nMasses\n\n1 1.0\n", ":5: field 'Masses': Masses needs the header's 'N atom types'"},
      {"bad-mass", "title\n\n2 atoms\n1 atom types\n\nMasses\n\n1 -3\n", ":8: field 'mass': expected a positive mass, found '-3'"},
      {"mass-columns", "title\n\n2 atoms\n1 atom types\n\nMasses\n\n1\n", ":8: field 'Masses': expected 'type mass', found '1'"},
      {"bad-label", "title\n\n2 atoms\n1 atom types\n\nAtom Type Labels\n\n2 C\n",
       ":8: field 'Atom Type Labels': expected 'type label' with a type in 1..1, found '2 C'"},
      {"huge-types", "title\n\n2 atoms\n99999999999 atom types\n\nMasses\n\n1 1\n",
       ":6: field 'Masses': the header's 99999999999 atom types exceed what the file could hold"},
  };
  for (const BadCase& c : cases) {
    const TempFile f(std::string(c.name) + ".data", c.text);
    EXPECT_EQ(load_error(f.path()), f.path() + c.expected) << c.name;
  }
  LoadOptions options;
  options.timestep = 5;
  EXPECT_EQ(load_error(testdata("lammps_data_sphere.data"), options),
            testdata("lammps_data_sphere.data") + ": --timestep applies to LAMMPS dumps; a LAMMPS data file holds one configuration");
}

}  // namespace
}  // namespace vicinity
