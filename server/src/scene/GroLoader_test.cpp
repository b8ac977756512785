// Tests of the GROMACS .gro loader (scene/GroLoader.cpp) through load_scene: fixed columns and
// their width from the decimal points, velocities, categorical residue/atom names and elements,
// radii in nm, the box line (3 and 9 numbers), frame selection and every bad-input message.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "base/InputError.h"
#include "scene/ElementRadii.h"
#include "scene/Loader.h"
#include "scene/TestFiles.h"

namespace vicinity {
namespace {

constexpr double kPosTol = 1e-5;

using testing::load_error;
using testing::TempFile;
using testing::testdata;

void expect_position(const Scene& scene, std::size_t i, double x, double y, double z) {
  testing::expect_position(scene, i, x, y, z, kPosTol);
}

// The labels of a categorical attribute, one per particle.
std::vector<std::string> labels_of(const Scene& scene, const std::string& name) {
  const Attribute* a = scene.find_attribute(name);
  EXPECT_NE(a, nullptr) << name;
  if (!a) return {};
  EXPECT_TRUE(a->categorical()) << name;
  std::vector<std::string> out;
  for (float v : a->values) out.push_back(a->labels.at(static_cast<std::size_t>(v)));
  return out;
}

bool has_note(const Scene& scene, const std::string& text) {
  return std::any_of(scene.notes().begin(), scene.notes().end(),
                     [&](const std::string& n) { return n.find(text) != std::string::npos; });
}

std::string atom_line(int resnr, const char* resname, const char* name, int nr, double x, double y, double z) {
  char buf[80];
  std::snprintf(buf, sizeof buf, "%5d%-5s%5s%5d%8.3f%8.3f%8.3f\n", resnr, resname, name, nr, x, y, z);
  return buf;
}

TEST(GroLoader, FirstFrameWithVelocitiesNamesAndElements) {
  const Scene scene = load_scene(testdata("gro_water_ions_two_frames.gro"));
  ASSERT_EQ(scene.size(), 5u);
  EXPECT_EQ(scene.format(), "gro (frame 1)");
  expect_position(scene, 0, 0.126, 1.624, 1.679);  // nm, as in the file
  expect_position(scene, 4, -0.5, 2.0, 0.25);
  EXPECT_EQ(labels_of(scene, "resname"), (std::vector<std::string>{"SOL", "SOL", "SOL", "NA", "CL"}));
  EXPECT_EQ(labels_of(scene, "name"), (std::vector<std::string>{"OW", "HW1", "HW2", "NA", "CL"}));
  EXPECT_EQ(labels_of(scene, "element"), (std::vector<std::string>{"O", "H", "H", "Na", "Cl"}));
  EXPECT_EQ(scene.find_attribute("resid")->values, (std::vector<float>{1, 1, 1, 2, 3}));
  EXPECT_EQ(scene.find_attribute("vx")->values, (std::vector<float>{-0.2f, -0.1f, 0.f, 0.1f, 0.2f}));
  EXPECT_EQ(scene.find_attribute("vz")->values[3], -0.0123f);
  // Van der Waals radii in nm: O 0.152, H 0.120, Na 0.227, Cl 0.175.
  EXPECT_NEAR(scene.radius(0), 0.152, 1e-6);
  EXPECT_NEAR(scene.radius(1), 0.120, 1e-6);
  EXPECT_NEAR(scene.radius(3), 0.227, 1e-6);
  EXPECT_NEAR(scene.radius(4), 0.175, 1e-6);
  EXPECT_TRUE(has_note(scene, "positions in nm, as in the file"));
  EXPECT_TRUE(has_note(scene, "step 0, frame 1 (the first; --model K or --timestep N loads another)"));
  ASSERT_TRUE(scene.box());
  EXPECT_EQ(scene.box()->a, Vec3d(3.01, 0, 0));
  EXPECT_EQ(scene.box()->b, Vec3d(0, 3.02, 0));
  EXPECT_EQ(scene.box()->c, Vec3d(0, 0, 3.03));
}

TEST(GroLoader, ModelAndTimestepPickLaterFrames) {
  LoadOptions options;
  options.model = 2;
  const Scene by_frame = load_scene(testdata("gro_water_ions_two_frames.gro"), options);
  expect_position(by_frame, 0, 0.226, 1.624, 1.679);
  EXPECT_EQ(by_frame.format(), "gro (frame 2)");
  options.model.reset();
  options.timestep = 5000;
  const Scene by_step = load_scene(testdata("gro_water_ions_two_frames.gro"), options);
  expect_position(by_step, 4, -0.4, 2.0, 0.25);
  EXPECT_TRUE(has_note(by_step, "step 5000, frame 2:"));
}

TEST(GroLoader, MissingFramesListWhatTheFileHas) {
  const std::string path = testdata("gro_water_ions_two_frames.gro");
  LoadOptions options;
  options.model = 3;
  EXPECT_EQ(load_error(path, options), path + ": no model 3; the file has 2 frame(s)");
  options.model.reset();
  options.timestep = 7;
  EXPECT_EQ(load_error(path, options), path + ": no frame with step= 7; the file has step 0, step 5000");
  options.timestep.reset();
  options.model = 0;
  EXPECT_EQ(load_error(path, options), "--model counts from 1, got 0");
}

TEST(GroLoader, TriclinicBoxWithoutVelocitiesAndGuessedProteinElements) {
  const Scene scene = load_scene(testdata("gro_peptide_triclinic.gro"));
  ASSERT_EQ(scene.size(), 6u);
  EXPECT_EQ(scene.find_attribute("vx"), nullptr);
  EXPECT_EQ(labels_of(scene, "element"), (std::vector<std::string>{"N", "C", "H", "C", "O", "N"}));  // CA is carbon
  EXPECT_EQ(labels_of(scene, "resname"), (std::vector<std::string>{"ALA", "ALA", "ALA", "ALA", "ALA", "GLY"}));
  expect_position(scene, 5, -12.345, -1.0, 100.5);
  ASSERT_TRUE(scene.box());
  EXPECT_EQ(scene.box()->a, Vec3d(5, 0, 0));
  EXPECT_EQ(scene.box()->b, Vec3d(1, 4, 0));
  EXPECT_EQ(scene.box()->c, Vec3d(0.5, 0.25, 3));
}

TEST(GroLoader, HigherPrecisionColumnsAreReadByTheDecimalPointDistance) {
  char a[96], b[96];
  std::snprintf(a, sizeof a, "%5d%-5s%5s%5d%10.5f%10.5f%10.5f\n", 1, "LIG", "C1", 1, 1.23456, -2.5, 3.0);
  std::snprintf(b, sizeof b, "%5d%-5s%5s%5d%10.5f%10.5f%10.5f\n", 1, "LIG", "O2", 2, 10.00001, 0.0, -0.00002);
  const TempFile f("precise.gro", std::string("precise\n2\n") + a + b + "1 1 1\n");
  const Scene scene = load_scene(f.path());
  expect_position(scene, 0, 1.23456, -2.5, 3.0);
  expect_position(scene, 1, 10.00001, 0.0, -0.00002);
}

TEST(GroLoader, UnknownElementEstimatesOneRadiusForAll) {
  const TempFile f("cg.gro", "martini\n2\n" + atom_line(1, "W", "W", 1, 0, 0, 0) + atom_line(2, "W", "W", 2, 0.47, 0, 0) + "1 1 1\n");
  const Scene scene = load_scene(f.path());
  EXPECT_FALSE(scene.has_per_particle_radius());
  EXPECT_NEAR(scene.global_radius(), 0.235, 1e-6);
  EXPECT_TRUE(has_note(scene, "no van der Waals radius for the element guessed from atom 'W' (residue 'W', line 3)"));
  EXPECT_EQ(labels_of(scene, "element"), (std::vector<std::string>{"X", "X"}));
}

TEST(GroLoader, ElementGuessFromAtomNames) {
  EXPECT_EQ(guess_element_from_atom_name("CA", "ALA"), "C");
  EXPECT_EQ(guess_element_from_atom_name("CA", "CA"), "Ca");
  EXPECT_EQ(guess_element_from_atom_name("NA", "NA"), "Na");
  EXPECT_EQ(guess_element_from_atom_name("1HB", "ALA"), "H");
  EXPECT_EQ(guess_element_from_atom_name("OW", "SOL"), "O");
  EXPECT_EQ(guess_element_from_atom_name("BB", "ALA"), "X");
  EXPECT_EQ(guess_element_from_atom_name("", ""), "X");
}

TEST(GroLoader, DetectedByExtension) {
  const TempFile f("conf.gro", "t\n1\n" + atom_line(1, "SOL", "OW", 1, 0, 0, 0) + "1 1 1\n");
  EXPECT_EQ(detect_format(f.path()), Format::Gro);
  EXPECT_EQ(format_from_name("gro"), Format::Gro);
}

TEST(GroLoader, BadInputMessagesNameFileLineAndField) {
  const std::string ok = atom_line(1, "SOL", "OW", 1, 0.1, 0.2, 0.3);
  struct Case {
    const char* name;
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {"empty", "", ": empty file"},
      {"no-count", "title\n", ":1: field 'count': file ends after the title line of frame 1"},
      {"bad-count", "title\nmany\n", ":2: field 'count': the second line of a .gro frame must be the atom count, found 'many'"},
      {"zero", "title\n0\n\n", ": no particles (frame 1 has 0 atoms)"},
      {"no-decimals", "title\n1\n    1SOL     OW    1   1   2   3\n1 1 1\n",
       ":3: field 'x': expected fixed-width x y z from column 21 (as '%8.3f'), found '    1SOL     OW    1   1   2   3'"},
      {"short", "title\n2\n" + ok + ok.substr(0, 40) + "\n1 1 1\n",
       ":4: expected positions up to column 44, the line has 40 characters"},
      {"bad-number", "title\n1\n    1SOL     OW    1   0.100   0.2x0   0.300\n1 1 1\n", ":3: field 'y': not a number: '   0.2x0'"},
      {"bad-resid", "title\n1\n    xSOL     OW    1   0.100   0.200   0.300\n1 1 1\n", ":3: field 'resid': not an integer: '    x'"},
      {"truncated", "title\n3\n" + ok + ok, ":5: file ends after 2 of the 3 atoms of the frame"},
      {"no-box", "title\n1\n" + ok, ":3: field 'box': file ends before the box line of frame 1"},
      {"bad-box", "title\n1\n" + ok + "1 2\n", ":4: field 'box': expected 3 or 9 box numbers (nm), found '1 2'"},
      {"nan-box", "title\n1\n" + ok + "1 nan 1\n", ":4: field 'box': not a number: 'nan'"},
      {"skipped-truncated", "title\n5\n" + ok, ":3: file ends inside frame 1 (5 atoms declared)"},
      {"nan-position", "title\n1\n    1SOL     OW    1     nan   0.200   0.300\n1 1 1\n",
       ":3: field 'x': position is nan (use --drop-invalid to drop such particles)"},
  };
  for (const Case& c : cases) {
    const TempFile f(std::string(c.name) + ".gro", c.text);
    LoadOptions options;
    if (std::string(c.name) == "skipped-truncated") options.model = 2;
    EXPECT_EQ(load_error(f.path(), options), f.path() + c.expected) << c.name;
  }
  LoadOptions options;
  options.model = 1;
  const TempFile xyz("a.xyz", "1\n\nC 0 0 0\n");
  EXPECT_EQ(load_error(xyz.path(), options), xyz.path() + ": --model applies to .gro, PDB and mmCIF files (LAMMPS dumps take --timestep)");
}

}  // namespace
}  // namespace vicinity
