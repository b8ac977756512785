// Tests of the PDB / mmCIF loader (scene/PdbLoader.cpp, through gemmi) via load_scene: altlocs
// (first kept), models (--model K), attributes and categorical labels, the CRYST1 / _cell box,
// elements missing from the element column, and the errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "base/InputError.h"
#include "scene/Loader.h"
#include "scene/TestFiles.h"

namespace vicinity {
namespace {

constexpr double kPosTol = 1e-4;

using testing::load_error;
using testing::TempFile;
using testing::testdata;

std::vector<std::string> labels_of(const Scene& scene, const std::string& name) {
  const Attribute* a = scene.find_attribute(name);
  EXPECT_NE(a, nullptr) << name;
  if (!a) return {};
  std::vector<std::string> out;
  for (float v : a->values) out.push_back(a->labels.at(static_cast<std::size_t>(v)));
  return out;
}

bool has_note(const Scene& scene, const std::string& text) {
  return std::any_of(scene.notes().begin(), scene.notes().end(),
                     [&](const std::string& n) { return n.find(text) != std::string::npos; });
}

TEST(PdbLoader, FirstModelFirstAltlocAttributesAndBox) {
  const Scene scene = load_scene(testdata("pdb_altloc_two_models.pdb"));
  ASSERT_EQ(scene.size(), 5u);  // 6 records, CA B dropped
  EXPECT_EQ(scene.format(), "pdb (model 1)");
  EXPECT_NEAR(scene.position(1).x, 11.639, kPosTol);  // CA A, not B
  EXPECT_EQ(labels_of(scene, "name"), (std::vector<std::string>{"N", "CA", "O", "CB", "O"}));
  EXPECT_EQ(labels_of(scene, "element"), (std::vector<std::string>{"N", "C", "O", "C", "O"}));  // CB: no column, C
  EXPECT_EQ(labels_of(scene, "resname"), (std::vector<std::string>{"ALA", "ALA", "ALA", "ALA", "HOH"}));
  EXPECT_EQ(labels_of(scene, "chain"), (std::vector<std::string>{"A", "A", "A", "A", "B"}));
  EXPECT_EQ(scene.find_attribute("occupancy")->values[1], 0.6f);
  EXPECT_EQ(scene.find_attribute("b_factor")->values[4], 30.f);
  EXPECT_EQ(scene.find_attribute("charge")->values, (std::vector<float>{0, 0, -1, 0, 0}));
  EXPECT_EQ(scene.find_attribute("resseq")->values, (std::vector<float>{1, 1, 1, 1, 2}));
  EXPECT_EQ(scene.find_attribute("hetatm")->values, (std::vector<float>{0, 0, 0, 0, 1}));
  EXPECT_NEAR(scene.radius(0), 1.55, 1e-6);
  EXPECT_NEAR(scene.radius(1), 1.70, 1e-6);
  EXPECT_TRUE(has_note(scene, "model 1 of 2 (the first; --model K loads another)"));
  EXPECT_TRUE(has_note(scene, "the first of each atom kept (2 records had an altloc)"));
  ASSERT_TRUE(scene.box());
  EXPECT_NEAR(scene.box()->a.x, 40, 1e-9);
  EXPECT_NEAR(scene.box()->b.x, 50 * std::cos(120 * M_PI / 180), 1e-9);  // gamma = 120 degrees
  EXPECT_NEAR(scene.box()->b.y, 50 * std::sin(120 * M_PI / 180), 1e-9);
  EXPECT_NEAR(scene.box()->c.z, 60, 1e-9);
}

TEST(PdbLoader, ModelOptionPicksTheModelBySerial) {
  LoadOptions options;
  options.model = 2;
  const Scene scene = load_scene(testdata("pdb_altloc_two_models.pdb"), options);
  EXPECT_EQ(scene.format(), "pdb (model 2)");
  EXPECT_NEAR(scene.position(0).x, 12.104, kPosTol);
  options.model = 5;
  const std::string path = testdata("pdb_altloc_two_models.pdb");
  EXPECT_EQ(load_error(path, options), path + ": no model 5; the file has models 1, 2");
}

TEST(PdbLoader, MmcifWithCellChargesAndAnIon) {
  const Scene scene = load_scene(testdata("mmcif_gly_zinc.cif"));
  ASSERT_EQ(scene.size(), 3u);
  EXPECT_EQ(scene.format(), "mmcif (model 1)");
  EXPECT_EQ(labels_of(scene, "element"), (std::vector<std::string>{"N", "C", "Zn"}));
  EXPECT_EQ(scene.find_attribute("charge")->values[2], 2.f);
  EXPECT_EQ(scene.find_attribute("resseq")->values[2], 101.f);  // the author's numbering
  EXPECT_NEAR(scene.radius(2), 1.39, 1e-6);
  EXPECT_NEAR(scene.position(2).z, 5.0, kPosTol);
  ASSERT_TRUE(scene.box());
  EXPECT_NEAR(scene.box()->b.y, 40, 1e-9);
}

TEST(PdbLoader, DetectedByExtensionAndUnknownElementsEstimateTheRadius) {
  EXPECT_EQ(format_from_name("pdb"), Format::Pdb);
  EXPECT_EQ(format_from_name("cif"), Format::Mmcif);
  const TempFile f("odd.pdb",
                   "ATOM      1  Q1  UNK A   1       0.000   0.000   0.000  1.00 10.00              \n"
                   "ATOM      2  Q2  UNK A   1       3.000   0.000   0.000  1.00 10.00              \n");
  EXPECT_EQ(detect_format(f.path()), Format::Pdb);
  const Scene scene = load_scene(f.path());
  EXPECT_FALSE(scene.has_per_particle_radius());
  EXPECT_NEAR(scene.global_radius(), 1.5, 1e-6);
  EXPECT_TRUE(has_note(scene, "one radius estimated for every atom"));
}

TEST(PdbLoader, BadInputIsOneLineNamingTheFile) {
  const TempFile empty("empty.pdb", "HEADER    NOTHING\nEND\n");
  EXPECT_EQ(load_error(empty.path()), empty.path() + ": no ATOM or HETATM records");
  const TempFile broken("broken.cif", "data_X\nloop_\n_atom_site.id\n_atom_site.Cartn_x\n1\n");
  const std::string message = load_error(broken.path());
  EXPECT_EQ(message.rfind(broken.path() + ": ", 0), 0u) << message;
  LoadOptions options;
  options.timestep = 3;
  EXPECT_EQ(load_error(testdata("mmcif_gly_zinc.cif"), options),
            testdata("mmcif_gly_zinc.cif") + ": --timestep applies to LAMMPS dumps and .gro files; PDB files take --model K");
}

}  // namespace
}  // namespace vicinity
