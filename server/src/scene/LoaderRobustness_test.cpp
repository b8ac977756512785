// Random truncations, byte flips and insertions of valid files of every format must either load
// (giving finite positions and positive radii) or throw InputError: never crash, hang, or throw
// anything else. `make test` also runs this under AddressSanitizer and UBSan.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "math/Rng.h"
#include "scene/Generators.h"
#include "scene/Loader.h"
#include "scene/SceneWriter.h"
#include "scene/TestFiles.h"

namespace vicinity {
namespace {

using testing::temp_path;
using testing::write_temp_file;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string sample_file(const std::string& name) {
  GeneratorParams p;
  p.count = 40;
  const Scene s = generate(GeneratorKind::Fireball, p);
  const std::string path = temp_path(name);
  if (name.ends_with(".csv")) write_csv(s, path);
  else if (name.ends_with("be.ply")) write_ply(s, path, PlyEncoding::BinaryBigEndian);
  else if (name.ends_with("ascii.ply")) write_ply(s, path, PlyEncoding::Ascii);
  else write_ply(s, path, PlyEncoding::BinaryLittleEndian);
  return read_file(path);
}

std::string lammps_sample() {
  std::string out;
  for (int step : {0, 100}) {
    out += "ITEM: TIMESTEP\n" + std::to_string(step) + "\nITEM: NUMBER OF ATOMS\n6\n";
    out += "ITEM: BOX BOUNDS xy xz yz pp pp pp\n-1 11 0.5\n-2 10 0.25\n0 10 0\n";
    out += "ITEM: ATOMS id type xs ys zs diameter vx\n";
    for (int i = 0; i < 6; ++i)
      out += std::to_string(i + 1) + " 1 0." + std::to_string(i + 1) + " 0.5 0.25 1.5 -0.3\n";
  }
  return out;
}

// Both paths of the data loader: a full-style triclinic file with Masses first, and a file whose
// Masses come after Atoms (read in a second pass), with type labels.
std::string lammps_data_sample(bool masses_last) {
  std::string out = "LAMMPS data file via write_data, version 2 Aug 2023, timestep = 0, units = real\n\n"
                    "6 atoms\n2 atom types\n\n0 12.5 xlo xhi\n-1 11 ylo yhi\n0 10 zlo zhi\n2.5 0 -1 xy xz yz\n\n";
  const std::string masses = "Masses\n\n1 15.9994\n2 1.008\n\n";
  if (!masses_last) out += masses + "Pair Coeffs # lj/cut\n\n1 0.1 3.1\n2 0 0\n\n";
  else out += "Atom Type Labels\n\n1 O\n2 H\n\n";
  out += "Atoms # full\n\n";
  for (int i = 0; i < 6; ++i)
    out += std::to_string(6 - i) + " 1 " + (i % 2 ? "2" : (masses_last ? "O" : "1")) + " -0.4 " + std::to_string(i) +
           ".5 2.25 3 " + (i == 2 ? "-1 0 1" : "0 0 0") + "\n";
  out += "\nVelocities\n\n1 0 0 0\n2 0 0 0\n\nBonds\n\n1 1 1 2\n\n";
  if (masses_last) out += masses;
  return out;
}

std::string gro_sample() {
  std::string out;
  for (int frame = 0; frame < 2; ++frame) {
    out += "Water t= " + std::to_string(frame) + ".0 step= " + std::to_string(frame * 10) + "\n    4\n";
    out += "    1SOL     OW    1   0.126   1.624   1.679 -0.2000  0.5000 -0.0123\n"
           "    1SOL    HW1    2   0.190   1.661   1.747 -0.1000  0.5000 -0.0123\n"
           "    2NA      NA    3   1.000   1.100   1.200  0.1000  0.5000 -0.0123\n"
           "    3CL      CL    4  -0.500   2.000   0.250  0.2000  0.5000 -0.0123\n"
           "   3.01000   3.02000   3.03000   0.00000   0.00000   1.00000   0.00000   0.50000   0.25000\n";
  }
  return out;
}

std::string xyz_sample() {
  return "5\nProperties=species:S:1:pos:R:3:vel:R:3 Lattice=\"10 0 0 0 10 0 0 0 10\"\n"
         "O 0 0 0 1 2 3\nH 0.9 0 0 1 2 3\nH -0.3 0.9 0 1 2 3\nC 5 5 5 0 0 0\nN 6 5 5 0 0 0\n";
}

void expect_loads_or_input_error(const std::string& content, const std::string& name, LoadOptions options) {
  const std::string path = write_temp_file(name, content);
  try {
    const Scene s = load_scene(path, options);
    for (std::size_t i = 0; i < s.size(); ++i) {
      ASSERT_TRUE(is_finite(s.position(i))) << path;
      ASSERT_TRUE(std::isfinite(s.radius(i)) && s.radius(i) > 0) << path;
    }
  } catch (const InputError& e) {
    ASSERT_GT(std::string(e.what()).size(), 0u);
  } catch (const std::exception& e) {
    FAIL() << path << ": unexpected exception " << e.what();
  }
  std::filesystem::remove(path);
}

void mutate_and_load(const std::string& valid, const std::string& name, std::uint64_t seed) {
  ASSERT_NO_THROW(load_scene(write_temp_file(name, valid)));  // the unmutated file is valid
  Rng rng(seed, 0);
  static constexpr char kInteresting[] = {'\n', '\r', ',', ' ', '-', '+', 'e', '.', '9', '0', '\0', '\xff', 'n', 'a'};
  for (int round = 0; round < 250; ++round) {
    std::string s = valid;
    switch (round % 4) {
      case 0:  // truncate
        s.resize(rng.uniform_below(static_cast<std::uint32_t>(s.size())));
        break;
      case 1:  // flip random bits
        for (int k = 0, n = 1 + static_cast<int>(rng.uniform_below(8)); k < n; ++k)
          s[rng.uniform_below(static_cast<std::uint32_t>(s.size()))] ^= static_cast<char>(1u << rng.uniform_below(8));
        break;
      case 2:  // overwrite with characters parsers care about
        for (int k = 0, n = 1 + static_cast<int>(rng.uniform_below(4)); k < n; ++k)
          s[rng.uniform_below(static_cast<std::uint32_t>(s.size()))] = kInteresting[rng.uniform_below(sizeof kInteresting)];
        break;
      default:  // insert or delete a run
        if (rng.uniform_below(2)) s.insert(rng.uniform_below(static_cast<std::uint32_t>(s.size())), rng.uniform_below(20) + 1, kInteresting[rng.uniform_below(sizeof kInteresting)]);
        else s.erase(rng.uniform_below(static_cast<std::uint32_t>(s.size())), rng.uniform_below(30) + 1);
        break;
    }
    LoadOptions options;
    options.drop_invalid = round % 8 < 4;
    expect_loads_or_input_error(s, name, options);
  }
}

TEST(LoaderRobustness, CsvMutations) { mutate_and_load(sample_file("fuzz.csv"), "fuzz.csv", 1); }
TEST(LoaderRobustness, PlyBinaryLittleEndianMutations) { mutate_and_load(sample_file("fuzz-le.ply"), "fuzz-le.ply", 2); }
TEST(LoaderRobustness, PlyBinaryBigEndianMutations) { mutate_and_load(sample_file("fuzz-be.ply"), "fuzz-be.ply", 3); }
TEST(LoaderRobustness, PlyAsciiMutations) { mutate_and_load(sample_file("fuzz-ascii.ply"), "fuzz-ascii.ply", 4); }
TEST(LoaderRobustness, LammpsMutations) { mutate_and_load(lammps_sample(), "fuzz.lammpstrj", 5); }
TEST(LoaderRobustness, LammpsDataMutations) { mutate_and_load(lammps_data_sample(false), "fuzz.data", 7); }
TEST(LoaderRobustness, LammpsDataMassesLastMutations) { mutate_and_load(lammps_data_sample(true), "fuzz2.data", 8); }
TEST(LoaderRobustness, PdbMutations) { mutate_and_load(read_file(testing::testdata("pdb_altloc_two_models.pdb")), "fuzz.pdb", 11); }
TEST(LoaderRobustness, MmcifMutations) { mutate_and_load(read_file(testing::testdata("mmcif_gly_zinc.cif")), "fuzz.cif", 12); }
TEST(LoaderRobustness, GroMutations) { mutate_and_load(gro_sample(), "fuzz.gro", 10); }
TEST(LoaderRobustness, XyzMutations) { mutate_and_load(xyz_sample(), "fuzz.xyz", 6); }

TEST(LoaderRobustness, BinaryGarbageWithPlyExtension) {
  Rng rng(9, 0);
  for (int round = 0; round < 50; ++round) {
    std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    for (int i = 0; i < 1200; ++i) s += static_cast<char>(rng.next_u32());
    expect_loads_or_input_error(s, "garbage.ply", {});
  }
}

TEST(LoaderRobustness, HugeDeclaredCountsFailFastWithoutAllocating) {
  const std::string lines = "1 2 3\n";
  expect_loads_or_input_error("ply\nformat ascii 1.0\nelement vertex 18446744073709551615\nproperty float x\nproperty float y\n"
                              "property float z\nend_header\n" + lines, "huge.ply", {});
  expect_loads_or_input_error("ply\nformat binary_little_endian 1.0\nelement face 999999999999\nproperty list uint uint i\n"
                              "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n\xff\xff\xff\xff",
                              "huge-list.ply", {});
  expect_loads_or_input_error("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n999999999999\nITEM: ATOMS x y z\n1 2 3\n", "huge.lammpstrj", {});
  expect_loads_or_input_error("999999999999\n\nC 1 2 3\n", "huge.xyz", {});
  expect_loads_or_input_error("t\n999999999999\n    1SOL     OW    1   0.126   1.624   1.679\n", "huge.gro", {});
  expect_loads_or_input_error("title\n\n999999999999 atoms\n\nAtoms # atomic\n\n1 1 0 0 0\n", "huge.data", {});
}

}  // namespace
}  // namespace vicinity
