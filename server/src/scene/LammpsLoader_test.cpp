// Tests of the LAMMPS text dump loader (scene/LammpsLoader.cpp) through load_scene: timestep
// selection, coordinate column priority, scaled coordinates in orthogonal and triclinic boxes,
// radii, skipped items and the errors a broken dump must give (file, line, field).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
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

// Positions are float32 relative to a double origin; every coordinate below is at most ~20 in
// magnitude, where a float step is ~2e-6.
constexpr double kPosTol = 1e-5;
constexpr double kRadiusTol = 1e-6;

using testing::load_error;
using testing::TempFile;
using testing::testdata;

// The first 9 lines of a one-block dump with an orthogonal 0..10 box; atom k (1-based) of the
// block is then on line 9 + k.
std::string header(std::uint64_t atoms, const std::string& columns, std::int64_t timestep = 0) {
  return "ITEM: TIMESTEP\n" + std::to_string(timestep) + "\nITEM: NUMBER OF ATOMS\n" + std::to_string(atoms) +
         "\nITEM: BOX BOUNDS pp pp pp\n0.0 10.0\n0.0 10.0\n0.0 10.0\nITEM: ATOMS " + columns + "\n";
}

void expect_position(const Scene& scene, std::size_t i, double x, double y, double z, double tol = kPosTol) {
  const Vec3d p = scene.position(i);
  EXPECT_NEAR(p.x, x, tol) << "particle " << i;
  EXPECT_NEAR(p.y, y, tol) << "particle " << i;
  EXPECT_NEAR(p.z, z, tol) << "particle " << i;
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

bool has_note_containing(const Scene& scene, const std::string& text) {
  return std::any_of(scene.notes().begin(), scene.notes().end(),
                     [&](const std::string& n) { return n.find(text) != std::string::npos; });
}

// --- timesteps -----------------------------------------------------------------------------------

TEST(LammpsLoader, LoadsFirstTimestepByDefault) {
  const Scene scene = load_scene(testdata("lammps_two_steps.lammpstrj"));
  ASSERT_EQ(scene.size(), 3u);
  expect_position(scene, 0, 1.0, 2.0, 3.0);
  expect_position(scene, 1, 4.5, 5.5, 6.5);
  expect_position(scene, 2, 7.25, 8.25, 9.25);
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"id", "type"}));
  expect_attribute(scene, "id", {1, 2, 3});
  expect_attribute(scene, "type", {1, 1, 2});
  EXPECT_EQ(scene.format(), "lammps dump (timestep 0)");
  EXPECT_TRUE(has_note_containing(scene, "timestep 0 (the first; --timestep N loads another)"));
  EXPECT_TRUE(has_note_containing(scene, "positions from columns x y z"));
}

TEST(LammpsLoader, TimestepOptionPicksTheMatchingBlockWithItsOwnAtomCount) {
  LoadOptions options;
  options.timestep = 100;  // the second block: 4 atoms after a block of 3
  const Scene scene = load_scene(testdata("lammps_two_steps.lammpstrj"), options);
  ASSERT_EQ(scene.size(), 4u);
  expect_position(scene, 0, 1.5, 2.5, 3.5);
  expect_position(scene, 1, 4.0, 5.0, 6.0);
  expect_position(scene, 2, 7.75, 8.75, 9.75);
  expect_position(scene, 3, 0.5, 0.25, 0.125);
  expect_attribute(scene, "id", {1, 2, 3, 4});
  expect_attribute(scene, "type", {1, 1, 2, 2});
  EXPECT_EQ(scene.format(), "lammps dump (timestep 100)");
  EXPECT_TRUE(has_note_containing(scene, "timestep 100"));
  EXPECT_FALSE(has_note_containing(scene, "the first"));
}

TEST(LammpsLoader, TimestepOptionSkipsSeveralBlocksOfDifferentSizes) {
  LoadOptions options;
  options.timestep = 200;  // after blocks of 3 and 4 atoms
  const Scene scene = load_scene(testdata("lammps_two_steps.lammpstrj"), options);
  ASSERT_EQ(scene.size(), 2u);
  expect_position(scene, 0, 9.0, 8.0, 7.0);
  expect_position(scene, 1, 6.0, 5.0, 4.0);
  expect_attribute(scene, "id", {7, 8});
  expect_attribute(scene, "type", {3, 3});
}

TEST(LammpsLoader, TimestepOptionCanNameTheFirstBlock) {
  LoadOptions options;
  options.timestep = 0;
  const Scene scene = load_scene(testdata("lammps_two_steps.lammpstrj"), options);
  ASSERT_EQ(scene.size(), 3u);
  expect_position(scene, 2, 7.25, 8.25, 9.25);
}

TEST(LammpsLoader, MissingTimestepListsTheAvailableOnes) {
  const std::string path = testdata("lammps_two_steps.lammpstrj");
  LoadOptions options;
  options.timestep = 50;
  const std::string error = load_error(path, options);
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("no timestep 50"), std::string::npos) << error;
  EXPECT_NE(error.find("the file has timesteps 0, 100, 200"), std::string::npos) << error;
}

TEST(LammpsLoader, NegativeTimestepValuesAreMatched) {
  const TempFile file("neg.lammpstrj",
                      header(1, "id x y z", -5) + "1 1 1 1\n" + header(1, "id x y z", 7) + "2 2 2 2\n");
  LoadOptions options;
  options.timestep = 7;
  const Scene scene = load_scene(file.path(), options);
  ASSERT_EQ(scene.size(), 1u);
  expect_position(scene, 0, 2, 2, 2);
  options.timestep = -5;
  const Scene first = load_scene(file.path(), options);
  ASSERT_EQ(first.size(), 1u);
  expect_position(first, 0, 1, 1, 1);
}

// --- coordinate columns --------------------------------------------------------------------------

TEST(LammpsLoader, SpceWaterDumpWithAllCoordinateSetsUsesXyz) {
  const Scene scene = load_scene(testdata("lammps_spce_water.lammpstrj"));
  ASSERT_EQ(scene.size(), 6u);
  // The wrapped x y z, not xu yu zu (z of molecule 1 and x of atom 5 differ by a box length).
  expect_position(scene, 0, 5.0, 6.0, 7.0);
  expect_position(scene, 1, 5.8, 6.6, 7.0);
  expect_position(scene, 2, 4.2, 6.6, 7.0);
  expect_position(scene, 3, 19.6, 10.0, 12.0);
  expect_position(scene, 4, 0.4, 10.6, 12.0);
  expect_position(scene, 5, 18.8, 10.6, 12.0);
  // id and type are attributes; no coordinate column is.
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"id", "type"}));
  expect_attribute(scene, "id", {1, 2, 3, 4, 5, 6});
  expect_attribute(scene, "type", {1, 2, 2, 1, 2, 2});
  for (const char* column : {"x", "y", "z", "xs", "ys", "zs", "xu", "yu", "zu", "xsu", "ysu", "zsu"})
    EXPECT_EQ(scene.find_attribute(column), nullptr) << column;
  EXPECT_TRUE(has_note_containing(scene, "positions from columns x y z; also in the file, not loaded: xu yu zu, "
                                         "xs ys zs, xsu ysu zsu"));
  EXPECT_EQ(scene.format(), "lammps dump (timestep 5000)");
}

TEST(LammpsLoader, UnwrappedIsPreferredOverScaled) {
  // Scaled values would map to other positions (box 0..10): xs 0.5 -> 5.
  const TempFile file("u.lammpstrj", header(2, "id xs ys zs xu yu zu") +
                                         "1 0.5 0.5 0.5 15.0 -3.0 2.5\n"
                                         "2 0.1 0.2 0.3 1.0 2.0 3.0\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 2u);
  expect_position(scene, 0, 15.0, -3.0, 2.5);
  expect_position(scene, 1, 1.0, 2.0, 3.0);
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"id"}));
  EXPECT_TRUE(has_note_containing(scene, "positions from columns xu yu zu (unwrapped); also in the file, not loaded: "
                                         "xs ys zs"));
}

TEST(LammpsLoader, ScaledIsPreferredOverScaledUnwrappedWhateverTheColumnOrder) {
  const TempFile file("s.lammpstrj", header(1, "xsu ysu zsu id xs ys zs") + "1.5 -0.5 2.0 9 0.25 0.5 0.75\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 1u);
  expect_position(scene, 0, 2.5, 5.0, 7.5);
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"id"}));
  expect_attribute(scene, "id", {9});
}

TEST(LammpsLoader, ScaledUnwrappedIsUsedWhenItIsTheOnlySet) {
  const TempFile file("su.lammpstrj", header(2, "id type xsu ysu zsu") + "1 1 1.5 -0.5 2.0\n2 1 0.0 0.1 0.2\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 2u);
  expect_position(scene, 0, 15.0, -5.0, 20.0);
  expect_position(scene, 1, 0.0, 1.0, 2.0);
  EXPECT_TRUE(has_note_containing(scene, "xsu ysu zsu (scaled, unwrapped)"));
}

TEST(LammpsLoader, IncompleteCoordinateSetIsPassedOver) {
  // x and y without z: the complete xu yu zu set is used, and x, y are not loaded as attributes.
  const TempFile file("p.lammpstrj", header(1, "id x y xu yu zu vx") + "4 1.0 2.0 3.0 4.0 5.0 -0.5\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 1u);
  expect_position(scene, 0, 3.0, 4.0, 5.0);
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"id", "vx"}));
  expect_attribute(scene, "vx", {-0.5f});
}

TEST(LammpsLoader, NoCompleteCoordinateSetIsAnError) {
  const TempFile file("none.lammpstrj", header(1, "id x y vx") + "1 1.0 2.0 3.0\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":9: field 'ATOMS': no complete set of coordinate columns"), std::string::npos)
      << error;
}

TEST(LammpsLoader, ScaledCoordinatesMapThroughAnOrthogonalBox) {
  const TempFile file("ortho.lammpstrj",
                      "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n3\nITEM: BOX BOUNDS pp ff sm\n"
                      "-5.0 15.0\n0.0 10.0\n2.0 4.0\n"
                      "ITEM: ATOMS id type xs ys zs\n"
                      "1 1 0.0 0.0 0.0\n"
                      "2 1 1.0 1.0 1.0\n"
                      "3 2 0.25 0.5 0.75\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 3u);
  // x = xlo + xs * (xhi - xlo), likewise y and z.
  expect_position(scene, 0, -5.0, 0.0, 2.0);
  expect_position(scene, 1, 15.0, 10.0, 4.0);
  expect_position(scene, 2, -5.0 + 0.25 * 20.0, 0.5 * 10.0, 2.0 + 0.75 * 2.0);
  EXPECT_TRUE(has_note_containing(scene, "xs ys zs (scaled by the box)"));
}

TEST(LammpsLoader, ScaledCoordinatesMapThroughATriclinicBox) {
  // The file's BOX BOUNDS lines: xlo_bound xhi_bound xy / ylo_bound yhi_bound xz / zlo_bound zhi_bound yz.
  const double xlo_bound = 0.0, xhi_bound = 13.0, xy = 2.0;
  const double ylo_bound = -3.5, yhi_bound = 6.0, xz = -1.0;
  const double zlo_bound = 3.0, zhi_bound = 9.0, yz = -1.5;
  // LAMMPS (Howto triclinic): the cell from its bounding box.
  const double xlo = xlo_bound - std::min({0.0, xy, xz, xy + xz});
  const double xhi = xhi_bound - std::max({0.0, xy, xz, xy + xz});
  const double ylo = ylo_bound - std::min(0.0, yz);
  const double yhi = yhi_bound - std::max(0.0, yz);
  const double zlo = zlo_bound, zhi = zhi_bound;
  ASSERT_DOUBLE_EQ(xlo, 1.0);
  ASSERT_DOUBLE_EQ(xhi, 11.0);
  ASSERT_DOUBLE_EQ(ylo, -2.0);
  ASSERT_DOUBLE_EQ(yhi, 6.0);
  const double lx = xhi - xlo, ly = yhi - ylo, lz = zhi - zlo;
  // Absolute position: r = lo + xs * a + ys * b + zs * c with a = (lx,0,0), b = (xy,ly,0), c = (xz,yz,lz).
  const auto expected = [&](double s0, double s1, double s2) {
    return Vec3d(xlo + s0 * lx + s1 * xy + s2 * xz, ylo + s1 * ly + s2 * yz, zlo + s2 * lz);
  };
  const double scaled[4][3] = {{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}, {0.5, 0.25, 0.75}, {0.1, 0.9, 0.3}};

  const Scene scene = load_scene(testdata("lammps_triclinic_scaled.lammpstrj"));
  ASSERT_EQ(scene.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const Vec3d e = expected(scaled[i][0], scaled[i][1], scaled[i][2]);
    expect_position(scene, i, e.x, e.y, e.z);
  }
  // The same numbers written out, as a check on the arithmetic above.
  expect_position(scene, 1, 12.0, 4.5, 9.0);
  expect_position(scene, 2, 5.75, -1.125, 7.5);
  expect_position(scene, 3, 3.5, 4.75, 4.8);
  expect_attribute(scene, "type", {1, 1, 2, 2});
}

TEST(LammpsLoader, TriclinicBoxAppliesToScaledUnwrappedToo) {
  const TempFile file("tri_su.lammpstrj",
                      "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS xy xz yz pp pp pp\n"
                      "0.0 13.0 2.0\n-3.5 6.0 -1.0\n3.0 9.0 -1.5\n"
                      "ITEM: ATOMS id xsu ysu zsu\n1 1.5 -0.5 2.0\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 1u);
  // Cell as in the test above: lo (1, -2, 3), lx 10, ly 8, lz 6, xy 2, xz -1, yz -1.5.
  expect_position(scene, 0, 1.0 + 1.5 * 10.0 - 0.5 * 2.0 + 2.0 * -1.0, -2.0 - 0.5 * 8.0 + 2.0 * -1.5, 3.0 + 2.0 * 6.0);
}

TEST(LammpsLoader, ScaledCoordinatesWithoutABoxAreAnError) {
  const TempFile file("nobox.lammpstrj",
                      "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: ATOMS id xs ys zs\n1 0.5 0.5 0.5\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":5: field 'ATOMS': scaled coordinates need an ITEM: BOX BOUNDS"),
            std::string::npos)
      << error;
}

TEST(LammpsLoader, UnscaledCoordinatesNeedNoBox) {
  const TempFile file("nobox_ok.lammpstrj",
                      "ITEM: TIMESTEP\n3\nITEM: NUMBER OF ATOMS\n1\nITEM: ATOMS id x y z\n1 0.5 -0.5 1.5\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 1u);
  expect_position(scene, 0, 0.5, -0.5, 1.5);
}

TEST(LammpsLoader, FarFromOriginPositionsKeepTheirRelativePrecision) {
  const TempFile file("far.lammpstrj",
                      header(2, "id x y z") + "1 1000000.001 -2000000.5 3.0\n2 1000000.003 -2000000.25 3.5\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 2u);
  expect_position(scene, 0, 1000000.001, -2000000.5, 3.0, 1e-6);
  expect_position(scene, 1, 1000000.003, -2000000.25, 3.5, 1e-6);
}

// --- radii ---------------------------------------------------------------------------------------

TEST(LammpsLoader, RadiusColumnGivesPerParticleRadii) {
  const TempFile file("r.lammpstrj", header(3, "id type x y z radius") +
                                         "1 1 0 0 0 0.5\n2 1 1 0 0 0.75\n3 2 2 0 0 1.0\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 3u);
  ASSERT_TRUE(scene.has_per_particle_radius());
  EXPECT_NEAR(scene.radius(0), 0.5, kRadiusTol);
  EXPECT_NEAR(scene.radius(1), 0.75, kRadiusTol);
  EXPECT_NEAR(scene.radius(2), 1.0, kRadiusTol);
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"id", "type"}));
  EXPECT_FALSE(has_note_containing(scene, "estimated"));
  // Bounds are those of the spheres.
  EXPECT_NEAR(scene.bounds().lo.x, -0.5, kPosTol);
  EXPECT_NEAR(scene.bounds().hi.x, 3.0, kPosTol);
  EXPECT_NEAR(scene.bounds().hi.y, 1.0, kPosTol);
}

TEST(LammpsLoader, DiameterColumnIsHalved) {
  const TempFile file("d.lammpstrj", header(3, "id x y z diameter") + "1 0 0 0 1.0\n2 1 0 0 2.0\n3 2 0 0 3.0\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 3u);
  ASSERT_TRUE(scene.has_per_particle_radius());
  EXPECT_NEAR(scene.radius(0), 0.5, kRadiusTol);
  EXPECT_NEAR(scene.radius(1), 1.0, kRadiusTol);
  EXPECT_NEAR(scene.radius(2), 1.5, kRadiusTol);
  EXPECT_EQ(scene.find_attribute("diameter"), nullptr);
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"id"}));
}

TEST(LammpsLoader, ConstantRadiusColumnBecomesOneGlobalRadius) {
  const TempFile file("rc.lammpstrj", header(2, "id x y z radius") + "1 0 0 0 0.3\n2 1 1 1 0.3\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 2u);
  EXPECT_FALSE(scene.has_per_particle_radius());
  EXPECT_NEAR(scene.radius(0), 0.3, kRadiusTol);
  EXPECT_NEAR(scene.radius(1), 0.3, kRadiusTol);
}

TEST(LammpsLoader, RadiusOptionReplacesTheRadiusColumn) {
  const TempFile file("ro.lammpstrj", header(2, "id x y z radius") + "1 0 0 0 0.5\n2 1 0 0 0.9\n");
  LoadOptions options;
  options.radius = 0.25;
  const Scene scene = load_scene(file.path(), options);
  ASSERT_EQ(scene.size(), 2u);
  EXPECT_FALSE(scene.has_per_particle_radius());
  EXPECT_NEAR(scene.radius(0), 0.25, kRadiusTol);
  EXPECT_NEAR(scene.radius(1), 0.25, kRadiusTol);
  EXPECT_TRUE(has_note_containing(scene, "radii in the file replaced by --radius"));
}

TEST(LammpsLoader, NoRadiusColumnEstimatesOne) {
  // Neighbours 2 apart: half the mean nearest-neighbour distance is 1.
  const TempFile file("est.lammpstrj", header(3, "id type x y z") + "1 1 0 0 0\n2 1 2 0 0\n3 1 4 0 0\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 3u);
  EXPECT_FALSE(scene.has_per_particle_radius());
  EXPECT_NEAR(scene.radius(0), 1.0, kRadiusTol);
  EXPECT_TRUE(has_note_containing(scene, "no radius in the file: estimated"));
}

TEST(LammpsLoader, RadiusOptionIsUsedInsteadOfTheEstimate) {
  const TempFile file("est2.lammpstrj", header(3, "id type x y z") + "1 1 0 0 0\n2 1 2 0 0\n3 1 4 0 0\n");
  LoadOptions options;
  options.radius = 0.4;
  const Scene scene = load_scene(file.path(), options);
  EXPECT_NEAR(scene.radius(0), 0.4, kRadiusTol);
  EXPECT_NEAR(scene.radius(2), 0.4, kRadiusTol);
  EXPECT_FALSE(has_note_containing(scene, "estimated"));
}

TEST(LammpsLoader, NegativeRadiusIsRejected) {
  const TempFile file("rneg.lammpstrj", header(2, "id x y z radius") + "1 0 0 0 0.5\n2 1 0 0 -0.5\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":11: field 'radius': radius must be positive, got -0.5"), std::string::npos)
      << error;
  EXPECT_NE(error.find("--drop-invalid"), std::string::npos) << error;
}

TEST(LammpsLoader, ZeroRadiusIsRejected) {
  const TempFile file("rzero.lammpstrj", header(2, "id x y z radius") + "1 0 0 0 0\n2 1 0 0 0.5\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":10: field 'radius': radius must be positive, got 0"), std::string::npos)
      << error;
}

TEST(LammpsLoader, ZeroDiameterIsRejectedNamingTheDiameterColumn) {
  const TempFile file("dzero.lammpstrj", header(1, "id x y z diameter") + "1 0 0 0 0\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":10: field 'diameter': radius must be positive"), std::string::npos) << error;
}

TEST(LammpsLoader, InvalidRadiusIsDroppedWithDropInvalid) {
  const TempFile file("rdrop.lammpstrj",
                      header(3, "id x y z radius") + "1 0 0 0 0.5\n2 1 0 0 -1\n3 2 0 0 0.75\n");
  LoadOptions options;
  options.drop_invalid = true;
  const Scene scene = load_scene(file.path(), options);
  ASSERT_EQ(scene.size(), 2u);
  EXPECT_EQ(scene.source_id(0), 0u);
  EXPECT_EQ(scene.source_id(1), 2u);
  EXPECT_NEAR(scene.radius(1), 0.75, kRadiusTol);
  expect_attribute(scene, "id", {1, 3});
}

// --- other items ---------------------------------------------------------------------------------

TEST(LammpsLoader, OtherItemsAreSkipped) {
  // dump_modify units yes / time yes put UNITS and TIME before TIMESTEP; any unknown item is skipped too.
  const TempFile file("items.lammpstrj",
                      "ITEM: UNITS\nreal\nITEM: TIME\n0.0\n"
                      "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\n"
                      "ITEM: SOMETHING ELSE\n1 2 3\n4 5 6\n"
                      "ITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\n"
                      "ITEM: ATOMS id x y z\n1 1 2 3\n2 4 5 6\n"
                      "ITEM: TIME\n2.5\n"
                      "ITEM: TIMESTEP\n10\nITEM: NUMBER OF ATOMS\n1\n"
                      "ITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\n"
                      "ITEM: ATOMS id x y z\n7 7 8 9\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 2u);
  expect_position(scene, 0, 1, 2, 3);
  expect_position(scene, 1, 4, 5, 6);
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"id"}));

  LoadOptions options;
  options.timestep = 10;
  const Scene second = load_scene(file.path(), options);
  ASSERT_EQ(second.size(), 1u);
  expect_position(second, 0, 7, 8, 9);
  expect_attribute(second, "id", {7});
}

TEST(LammpsLoader, BlankLinesBetweenItemsAndCrlfLineEndingsAreAccepted) {
  const TempFile file("crlf.lammpstrj",
                      "ITEM: TIMESTEP\r\n0\r\n\r\nITEM: NUMBER OF ATOMS\r\n2\r\nITEM: BOX BOUNDS pp pp pp\r\n"
                      "0 10\r\n0 10\r\n0 10\r\nITEM: ATOMS id x y z\r\n1 1.5 2.5 3.5\r\n2 4.5 5.5 6.5\r\n");
  const Scene scene = load_scene(file.path());
  ASSERT_EQ(scene.size(), 2u);
  expect_position(scene, 0, 1.5, 2.5, 3.5);
  expect_position(scene, 1, 4.5, 5.5, 6.5);
  EXPECT_EQ(attribute_names(scene), (std::vector<std::string>{"id"}));
}

TEST(LammpsLoader, FormatIsDetectedFromDumpNameAndFromContent) {
  const std::string body = header(1, "id x y z") + "1 1 2 3\n";
  const TempFile named("dump.water", body);
  EXPECT_EQ(detect_format(named.path()), Format::Lammps);
  EXPECT_EQ(load_scene(named.path()).size(), 1u);
  const TempFile content("snapshot.data", body);
  EXPECT_EQ(detect_format(content.path()), Format::Lammps);
  const Scene scene = load_scene(content.path());
  ASSERT_EQ(scene.size(), 1u);
  expect_position(scene, 0, 1, 2, 3);
}

// --- bad input -----------------------------------------------------------------------------------

TEST(LammpsLoader, TruncatedAtomBlockIsAnError) {
  const TempFile file("trunc.lammpstrj", header(3, "id x y z") + "1 0 0 0\n2 1 1 1\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":11: field 'ATOMS': file ends inside the atoms of timestep 0 (3 declared)"),
            std::string::npos)
      << error;
}

TEST(LammpsLoader, TruncatedSkippedBlockIsAnError) {
  const TempFile file("trunc_skip.lammpstrj", header(3, "id x y z", 40) + "1 0 0 0\n");
  LoadOptions options;
  options.timestep = 80;
  const std::string error = load_error(file.path(), options);
  EXPECT_NE(error.find(file.path() + ":10: field 'ATOMS': file ends inside the atoms of timestep 40 (3 declared)"),
            std::string::npos)
      << error;
}

TEST(LammpsLoader, NonNumericFieldNamesLineAndColumn) {
  const TempFile file("nan_text.lammpstrj", header(3, "id type x y z") + "1 1 0 0 0\n2 1 1.0 abc 3.0\n3 1 2 2 2\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":11: field 'y': not a number: 'abc'"), std::string::npos) << error;
}

TEST(LammpsLoader, NonNumericAttributeNamesItsColumn) {
  const TempFile file("type_text.lammpstrj", header(1, "id type x y z") + "1 O 0 0 0\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":10: field 'type': not a number: 'O'"), std::string::npos) << error;
}

TEST(LammpsLoader, WrongColumnCountIsAnError) {
  const TempFile few("few.lammpstrj", header(2, "id type x y z") + "1 1 0 0 0\n2 1 1 1\n");
  const std::string error = load_error(few.path());
  EXPECT_NE(error.find(few.path() + ":11: expected 5 columns as in ITEM: ATOMS, found 4"), std::string::npos) << error;

  const TempFile many("many.lammpstrj", header(1, "id type x y z") + "1 1 0 0 0 9\n");
  const std::string error2 = load_error(many.path());
  EXPECT_NE(error2.find(many.path() + ":10: expected 5 columns as in ITEM: ATOMS, found 6"), std::string::npos)
      << error2;
}

TEST(LammpsLoader, AtomsWithoutNumberOfAtomsIsAnError) {
  const TempFile file("no_count.lammpstrj",
                      "ITEM: TIMESTEP\n0\nITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\nITEM: ATOMS id x y z\n1 0 0 0\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":7: field 'ATOMS': ITEM: ATOMS before ITEM: TIMESTEP and ITEM: NUMBER OF ATOMS"),
            std::string::npos)
      << error;
}

TEST(LammpsLoader, AtomsWithoutTimestepIsAnError) {
  const TempFile file("no_step.lammpstrj", "ITEM: NUMBER OF ATOMS\n1\nITEM: ATOMS id x y z\n1 0 0 0\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":3: field 'ATOMS': ITEM: ATOMS before ITEM: TIMESTEP"), std::string::npos)
      << error;
}

TEST(LammpsLoader, FileThatIsNotADumpIsAnError) {
  const TempFile file("not_a_dump.lammpstrj", "x,y,z\n1,2,3\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":1: expected an 'ITEM:' line, found 'x,y,z'"), std::string::npos) << error;

  // Also when --format lammps is forced on a file with another extension.
  const TempFile csv("points.csv", "x,y,z\n1,2,3\n");
  LoadOptions options;
  options.format = Format::Lammps;
  const std::string error2 = load_error(csv.path(), options);
  EXPECT_NE(error2.find(csv.path() + ":1: expected an 'ITEM:' line"), std::string::npos) << error2;
}

TEST(LammpsLoader, FileWithoutTimestepBlockIsAnError) {
  const TempFile empty("empty.lammpstrj", "");
  const std::string error = load_error(empty.path());
  EXPECT_NE(error.find(empty.path() + ": no 'ITEM: TIMESTEP' block"), std::string::npos) << error;

  const TempFile only_units("units.lammpstrj", "ITEM: UNITS\nlj\n");
  const std::string error2 = load_error(only_units.path());
  EXPECT_NE(error2.find(only_units.path() + ": no 'ITEM: TIMESTEP' block"), std::string::npos) << error2;
}

TEST(LammpsLoader, NonIntegerTimestepOrCountIsAnError) {
  const TempFile step("step.lammpstrj", "ITEM: TIMESTEP\n1.5\n");
  const std::string error = load_error(step.path());
  EXPECT_NE(error.find(step.path() + ":2: field 'TIMESTEP': expected an integer, found '1.5'"), std::string::npos)
      << error;

  const TempFile count("count.lammpstrj", "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\nmany\n");
  const std::string error2 = load_error(count.path());
  EXPECT_NE(error2.find(count.path() + ":4: field 'NUMBER OF ATOMS': expected an integer, found 'many'"),
            std::string::npos)
      << error2;

  const TempFile negative("negative.lammpstrj", "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n-3\n");
  const std::string error3 = load_error(negative.path());
  EXPECT_NE(error3.find(negative.path() + ":4: field 'NUMBER OF ATOMS': negative atom count"), std::string::npos)
      << error3;

  const TempFile ends("ends.lammpstrj", "ITEM: TIMESTEP\n");
  const std::string error4 = load_error(ends.path());
  EXPECT_NE(error4.find(ends.path() + ":1: field 'TIMESTEP': file ends after ITEM: TIMESTEP"), std::string::npos)
      << error4;
}

TEST(LammpsLoader, MalformedBoxBoundsIsAnError) {
  const TempFile file("box.lammpstrj",
                      "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 ten\n0 10\n"
                      "ITEM: ATOMS id x y z\n1 0 0 0\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":7: field 'BOX BOUNDS': expected 2 numbers, found '0 ten'"), std::string::npos)
      << error;

  // A triclinic header needs the tilt factor on each line.
  const TempFile tri("tri.lammpstrj",
                     "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS xy xz yz pp pp pp\n0 10 1\n0 10\n");
  const std::string error2 = load_error(tri.path());
  EXPECT_NE(error2.find(tri.path() + ":7: field 'BOX BOUNDS': expected 3 numbers, found '0 10'"), std::string::npos)
      << error2;
}

TEST(LammpsLoader, DuplicateColumnIsAnError) {
  const TempFile file("dup.lammpstrj", header(1, "id x y z id") + "1 0 0 0 1\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":9: field 'id': column appears twice in ITEM: ATOMS"), std::string::npos)
      << error;
}

TEST(LammpsLoader, NanPositionIsRejectedNamingLineAndField) {
  const TempFile file("nan.lammpstrj", header(3, "id type x y z") + "1 1 0 0 0\n2 1 nan 1 1\n3 1 2 2 2\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":11: field 'x': position is nan"), std::string::npos) << error;
  EXPECT_NE(error.find("--drop-invalid"), std::string::npos) << error;
}

TEST(LammpsLoader, InfinitePositionInScaledColumnNamesThatColumn) {
  const TempFile file("inf.lammpstrj", header(1, "id xs ys zs") + "1 0.5 0.5 inf\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":10: field 'zs': position is inf"), std::string::npos) << error;
}

TEST(LammpsLoader, NanScaledCoordinateInATriclinicBoxIsDroppedWithDropInvalid) {
  const std::string box =
      "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n3\nITEM: BOX BOUNDS xy xz yz pp pp pp\n"
      "0.0 13.0 2.0\n-3.5 6.0 -1.0\n3.0 9.0 -1.5\nITEM: ATOMS id xs ys zs\n";
  const TempFile file("tri_nan.lammpstrj", box + "1 0 0 0\n2 0.5 nan 0.5\n3 1 1 1\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":11: field 'ys': position is nan"), std::string::npos) << error;

  LoadOptions options;
  options.drop_invalid = true;
  const Scene scene = load_scene(file.path(), options);
  ASSERT_EQ(scene.size(), 2u);
  EXPECT_EQ(scene.source_id(1), 2u);
  expect_position(scene, 0, 1.0, -2.0, 3.0);   // the cell's lower corner
  expect_position(scene, 1, 12.0, 4.5, 9.0);   // lo + a + b + c
  expect_attribute(scene, "id", {1, 3});
}

TEST(LammpsLoader, InvalidPositionsAreDroppedWithDropInvalidKeepingSourceIds) {
  const TempFile file("drop.lammpstrj",
                      header(5, "id type x y z") + "1 1 0 0 0\n2 1 nan 1 1\n3 2 2 2 2\n4 2 3 -inf 3\n5 1 4 4 4\n");
  LoadOptions options;
  options.drop_invalid = true;
  const Scene scene = load_scene(file.path(), options);
  ASSERT_EQ(scene.size(), 3u);
  EXPECT_EQ(scene.source_id(0), 0u);
  EXPECT_EQ(scene.source_id(1), 2u);
  EXPECT_EQ(scene.source_id(2), 4u);
  expect_position(scene, 0, 0, 0, 0);
  expect_position(scene, 1, 2, 2, 2);
  expect_position(scene, 2, 4, 4, 4);
  expect_attribute(scene, "id", {1, 3, 5});
  expect_attribute(scene, "type", {1, 2, 1});
  EXPECT_TRUE(has_note_containing(scene, "dropped 2 invalid particle(s) of 5 (--drop-invalid)"));
}

TEST(LammpsLoader, AllParticlesInvalidIsAnErrorEvenWithDropInvalid) {
  const TempFile file("alldrop.lammpstrj", header(2, "id x y z") + "1 nan 0 0\n2 0 nan 0\n");
  LoadOptions options;
  options.drop_invalid = true;
  const std::string error = load_error(file.path(), options);
  EXPECT_NE(error.find(file.path() + ": all 2 particles are invalid and were dropped"), std::string::npos) << error;
}

TEST(LammpsLoader, EmptyAtomBlockIsAnError) {
  const TempFile file("zero.lammpstrj", header(0, "id x y z"));
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ": no particles"), std::string::npos) << error;
}

TEST(LammpsLoader, MoreThanMaxParticlesIsRejected) {
  const TempFile file("max.lammpstrj", header(3, "id x y z") + "1 0 0 0\n2 1 1 1\n3 2 2 2\n");
  LoadOptions options;
  options.max_particles = 2;
  const std::string error = load_error(file.path(), options);
  EXPECT_NE(error.find(file.path() + ":"), std::string::npos) << error;
  EXPECT_NE(error.find("declares 3 particles, more than --max-particles 2"), std::string::npos) << error;

  options.max_particles = 3;
  EXPECT_EQ(load_scene(file.path(), options).size(), 3u);
}

TEST(LammpsLoader, DeclaredCountAboveTheParticleIdLimitIsRejected) {
  const TempFile file("huge.lammpstrj", header(5000000000ull, "id x y z") + "1 0 0 0\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find("declares 5000000000 particles, more than --max-particles 4294967295"), std::string::npos)
      << error;
}

TEST(LammpsLoader, LyingAtomCountInATinyFileEndsAsTruncated) {
  // A billion atoms declared, one present: the loader must not reserve for the declared count.
  const TempFile file("liar.lammpstrj", header(1000000000, "id x y z") + "1 0 0 0\n");
  const std::string error = load_error(file.path());
  EXPECT_NE(error.find(file.path() + ":10: field 'ATOMS': file ends inside the atoms of timestep 0 (1000000000 "
                                     "declared)"),
            std::string::npos)
      << error;
}

TEST(LammpsLoader, MissingTimestepListShortensLongLists) {
  std::string body;
  for (int step = 0; step < 25; ++step) body += header(1, "id x y z", step * 10) + "1 0 0 0\n";
  const TempFile file("long.lammpstrj", body);
  LoadOptions options;
  options.timestep = 5;
  const std::string error = load_error(file.path(), options);
  EXPECT_NE(error.find("no timestep 5; the file has timesteps 0, 10, 20,"), std::string::npos) << error;
  EXPECT_NE(error.find(", 190, ... (25 in all)"), std::string::npos) << error;
  EXPECT_EQ(error.find("200"), std::string::npos) << error;
  options.timestep = 240;  // the last block
  const Scene scene = load_scene(file.path(), options);
  EXPECT_EQ(scene.format(), "lammps dump (timestep 240)");
}

TEST(LammpsLoader, MaxParticlesAppliesToTheSelectedTimestepOnly) {
  LoadOptions options;
  options.max_particles = 2;
  options.timestep = 200;  // 2 atoms; the earlier blocks of 3 and 4 are skipped
  EXPECT_EQ(load_scene(testdata("lammps_two_steps.lammpstrj"), options).size(), 2u);
  options.timestep = 100;
  const std::string error = load_error(testdata("lammps_two_steps.lammpstrj"), options);
  EXPECT_NE(error.find("declares 4 particles, more than --max-particles 2"), std::string::npos) << error;
}

}  // namespace
}  // namespace vicinity
