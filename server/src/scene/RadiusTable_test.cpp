// --radius-table FILE: parsing and its errors, and the radii it gives in each loader that
// otherwise takes van der Waals radii.
#include "scene/RadiusTable.h"

#include <gtest/gtest.h>

#include <functional>

#include "base/InputError.h"
#include "scene/Loader.h"
#include "scene/TestFiles.h"

namespace vicinity {
namespace {

using testing::TempFile;
using testing::testdata;

std::string load_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(RadiusTable, KeysMatchExactlyThenIgnoringCase) {
  const TempFile f("radii.txt", "# element radius\nC 1.9\ncl 2.0   # chlorine\n\n2 0.7\nOW 0.16\n");
  const RadiusTable t = RadiusTable::load(f.path());
  EXPECT_EQ(*t.find("C"), 1.9);
  EXPECT_EQ(*t.find("Cl"), 2.0);
  EXPECT_EQ(*t.find("2"), 0.7);
  EXPECT_FALSE(t.find("N"));
}

TEST(RadiusTable, BadLinesNameFileLineAndField) {
  const TempFile three("three.txt", "C 1.7\nN 1 2\n");
  EXPECT_EQ(load_error_of([&] { RadiusTable::load(three.path()); }),
            three.path() + ":2: field 'radius': expected 'KEY RADIUS' (an element or type and a radius), found 'N 1 2'");
  const TempFile negative("neg.txt", "C -1\n");
  EXPECT_EQ(load_error_of([&] { RadiusTable::load(negative.path()); }), negative.path() + ":1: field 'radius': expected a positive radius, found '-1'");
  const TempFile twice("twice.txt", "C 1\nC 2\n");
  EXPECT_EQ(load_error_of([&] { RadiusTable::load(twice.path()); }), twice.path() + ":2: field 'key': 'C' is given twice");
  const TempFile empty("empty.txt", "# nothing\n");
  EXPECT_EQ(load_error_of([&] { RadiusTable::load(empty.path()); }), empty.path() + ": no 'KEY RADIUS' lines");
}

TEST(RadiusTable, OverridesVanDerWaalsRadiiInEachLoader) {
  const TempFile table("radii.txt", "O 0.5\nH 0.25\nNa 0.9\nCl 0.8\nC 0.6\nN 0.55\n1 0.4\n2 0.3\n");
  LoadOptions options;
  options.radius_table = table.path();
  const Scene xyz = load_scene(testdata("xyz_water.xyz"), options);
  EXPECT_FLOAT_EQ(xyz.radius(0), 0.5f);
  const Scene gro = load_scene(testdata("gro_water_ions_two_frames.gro"), options);
  EXPECT_FLOAT_EQ(gro.radius(0), 0.5f);  // as given: the file's unit, nm
  EXPECT_FLOAT_EQ(gro.radius(3), 0.9f);
  const Scene pdb = load_scene(testdata("pdb_altloc_two_models.pdb"), options);
  EXPECT_FLOAT_EQ(pdb.radius(0), 0.55f);
  // LAMMPS data in LJ units: by type number, where masses give no element.
  const Scene lj = load_scene(testdata("lammps_data_atomic_lj.data"), options);
  ASSERT_TRUE(lj.has_per_particle_radius());
  EXPECT_FLOAT_EQ(lj.radius(0), 0.4f);  // type 1
  EXPECT_FLOAT_EQ(lj.radius(2), 0.3f);  // type 2
}

}  // namespace
}  // namespace vicinity
