#include "scene/Generators.h"

#include <gtest/gtest.h>

#include "scene/Loader.h"
#include "scene/RadiusEstimate.h"
#include "scene/SceneWriter.h"
#include "scene/TestFiles.h"

namespace vicinity {
namespace {

using testing::expect_input_error;
using testing::temp_path;

Scene gen(GeneratorKind kind, std::uint64_t n = 1000, std::uint64_t seed = 1) {
  GeneratorParams p;
  p.count = n;
  p.seed = seed;
  return generate(kind, p);
}

TEST(Generators, SphereAtOffset) {
  GeneratorParams p;
  p.offset = {1e6, -2, 3};
  p.radius = 0.5;
  const Scene s = generate(GeneratorKind::Sphere, p);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s.position(0), Vec3d(1e6, -2, 3));
  EXPECT_FLOAT_EQ(s.radius(0), 0.5f);
  EXPECT_EQ(s.bounds().lo, Vec3d(1e6 - 0.5, -2.5, 2.5));
}

TEST(Generators, PairAndOverlapDistances) {
  const Scene pair = gen(GeneratorKind::Pair);
  ASSERT_EQ(pair.size(), 2u);
  EXPECT_EQ(pair.position(0), Vec3d(-1.5, 0, 0));
  EXPECT_EQ(pair.position(1), Vec3d(1.5, 0, 0));
  EXPECT_FLOAT_EQ(pair.find_attribute("index")->values[1], 1.f);

  GeneratorParams p;
  p.distance = 0.5;
  const Scene overlap = generate(GeneratorKind::Overlap, p);
  EXPECT_DOUBLE_EQ(overlap.position(1).x - overlap.position(0).x, 0.5);
  p.distance = 2.0;
  expect_input_error([&] { generate(GeneratorKind::Overlap, p); }, {"below twice the radius"});
}

TEST(Generators, RandomIsExactDeterministicAndInsideTheCube) {
  const Scene a = gen(GeneratorKind::Random, 5000, 7), b = gen(GeneratorKind::Random, 5000, 7), c = gen(GeneratorKind::Random, 5000, 8);
  ASSERT_EQ(a.size(), 5000u);
  int same_as_c = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.position(i), b.position(i));
    same_as_c += a.position(i) == c.position(i);
    const Vec3d p = a.position(i);
    ASSERT_TRUE(p.x >= 0 && p.x < 1 && p.y >= 0 && p.y < 1 && p.z >= 0 && p.z < 1);
  }
  EXPECT_EQ(same_as_c, 0);
  EXPECT_FLOAT_EQ(a.global_radius(), 0.004f);
}

TEST(Generators, CylinderIsATouchingLatticeOfAboutNParticles) {
  const Scene s = gen(GeneratorKind::Cylinder, 20000);
  EXPECT_NEAR(static_cast<double>(s.size()), 20000.0, 0.06 * 20000);
  const float r = s.global_radius();
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3d p = s.position(i);
    ASSERT_LE(std::hypot(p.x, p.y), 0.5 + 1e-9);
  }
  // Touching on a cubic lattice: nearest neighbours are exactly one diameter apart.
  EXPECT_NEAR(estimate_radius(s.x(), s.y(), s.z()).radius, r, 1e-4 * r);
}

TEST(Generators, FireballIsAJitteredBallOfAboutNParticles) {
  const Scene s = gen(GeneratorKind::Fireball, 20000);
  EXPECT_NEAR(static_cast<double>(s.size()), 20000.0, 0.06 * 20000);
  for (std::size_t i = 0; i < s.size(); ++i) ASSERT_LE(length(s.position(i)), 0.5 + 1e-7);
  // Jitter brings neighbours closer than the lattice spacing, so spheres overlap.
  EXPECT_LT(estimate_radius(s.x(), s.y(), s.z()).radius, 0.95f * s.global_radius());
  EXPECT_EQ(gen(GeneratorKind::Fireball, 20000).position(1234), s.position(1234));
}

TEST(Generators, BadParametersAreErrors) {
  GeneratorParams p;
  p.count = 0;
  expect_input_error([&] { generate(GeneratorKind::Random, p); }, {"-n must be"});
  p.count = 10;
  p.radius = -1;
  expect_input_error([&] { generate(GeneratorKind::Fireball, p); }, {"--radius must be a positive"});
}

// Every generator's output survives a write and a load in each encoding.
TEST(Generators, RoundTripThroughEveryWriter) {
  for (GeneratorKind kind : {GeneratorKind::Cylinder, GeneratorKind::Fireball, GeneratorKind::Random, GeneratorKind::Pair}) {
    GeneratorParams p;
    p.count = 500;
    p.offset = {10, 20, 30};
    const Scene original = generate(kind, p);
    for (int writer = 0; writer < 4; ++writer) {
      const std::string path = temp_path(writer == 3 ? "round.csv" : "round.ply");
      if (writer == 3) write_csv(original, path);
      else write_ply(original, path, static_cast<PlyEncoding>(writer));
      const Scene loaded = load_scene(path);
      ASSERT_EQ(loaded.size(), original.size()) << path;
      ASSERT_EQ(loaded.attributes().size(), original.attributes().size());
      EXPECT_FLOAT_EQ(loaded.global_radius(), original.global_radius());
      for (std::size_t i = 0; i < original.size(); ++i) {
        const Vec3d d = loaded.position(i) - original.position(i);
        ASSERT_LT(length(d), 1e-5) << path << " particle " << i;
        for (std::size_t a = 0; a < original.attributes().size(); ++a)
          ASSERT_EQ(loaded.attributes()[a].values[i], original.attributes()[a].values[i]);
      }
    }
  }
}

TEST(Generators, FarScenesAreWrittenInDoublePrecision) {
  GeneratorParams p;
  p.distance = 0.002;
  p.radius = 0.0004;
  p.offset = {1e6, 1e6, 1e6};
  const Scene original = generate(GeneratorKind::Pair, p);
  const std::string path = temp_path("far.ply");
  write_ply(original, path);
  const Scene loaded = load_scene(path);
  EXPECT_NEAR(loaded.position(1).x - loaded.position(0).x, 0.002, 1e-9);
}

}  // namespace
}  // namespace vicinity
