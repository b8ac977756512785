#include "scene/OverlapCheck.h"

#include <gtest/gtest.h>

#include "scene/Generators.h"
#include "scene/SceneBuilder.h"

namespace vicinity {
namespace {

// A cubic lattice of spacing 1 with radius r: each sphere overlaps the neighbours nearer than 2r.
Scene lattice(double r, int side = 14) {
  ColumnLayout layout;
  layout.has_radius = true;
  SceneBuilder b("lattice", "test", {}, layout);
  std::uint64_t line = 0;
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j)
      for (int k = 0; k < side; ++k) {
        const double p[3] = {static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)};
        b.add(p, r, nullptr, RecordRef::line(++line));
      }
  return std::move(b).finish();
}

TEST(OverlapCheck, LatticeCountsAreTheGeometrys) {
  EXPECT_EQ(estimate_overlaps(lattice(0.5)).median, 0u);   // touching: no overlap
  EXPECT_EQ(estimate_overlaps(lattice(0.6)).median, 6u);   // the 6 face neighbours at distance 1
  EXPECT_EQ(estimate_overlaps(lattice(0.75)).median, 18u);  // + 12 edge neighbours at sqrt 2 (interior spheres)
  EXPECT_FALSE(estimate_overlaps(lattice(0.6)).radius_looks_wrong());
  const OverlapEstimate wrong = estimate_overlaps(lattice(0.75));
  EXPECT_TRUE(wrong.radius_looks_wrong());
  EXPECT_NE(radius_warning(wrong).find("the median sphere overlaps 18 others (more than 12)"), std::string::npos);
  EXPECT_EQ(radius_warning(estimate_overlaps(lattice(0.5))), "");
}

TEST(OverlapCheck, NormalGeneratedScenesPassAndAHugeRadiusDoesNot) {
  GeneratorParams p;
  p.count = 20000;
  EXPECT_FALSE(estimate_overlaps(generate(GeneratorKind::Fireball, p)).radius_looks_wrong());
  EXPECT_FALSE(estimate_overlaps(generate(GeneratorKind::Random, p)).radius_looks_wrong());
  p.radius = 0.5;  // in the unit cube: every sphere overlaps thousands
  const OverlapEstimate blob = estimate_overlaps(generate(GeneratorKind::Random, p));
  EXPECT_EQ(blob.median, kOverlapCountCap);
  EXPECT_NE(radius_warning(blob).find("overlaps at least 1000 others"), std::string::npos);
}

TEST(OverlapCheck, DuplicatesAreNotOverlaps) {
  ColumnLayout layout;
  layout.has_radius = true;
  SceneBuilder b("pile", "test", {}, layout);
  for (std::uint64_t i = 0; i < 1000; ++i) {
    const double p[3] = {0, 0, 0};
    b.add(p, 1.0, nullptr, RecordRef::line(i + 1));
  }
  const Scene pile = std::move(b).finish();
  EXPECT_EQ(estimate_overlaps(pile).median, 0u);
  EXPECT_EQ(estimate_overlaps(pile).sampled, 1u);
}

}  // namespace
}  // namespace vicinity
