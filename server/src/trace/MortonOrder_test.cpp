// The Morton order against the Z-order curve's definition and on lattices: a permutation whose
// aligned runs of 8 are 2x2x2 blocks of neighbours, whatever order the scene lists them in.
#include "trace/MortonOrder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "math/Rng.h"
#include "scene/SceneBuilder.h"

namespace vicinity {
namespace {

Scene spheres(const std::vector<Vec3d>& centres) {
  ColumnLayout layout;
  layout.has_radius = true;
  SceneBuilder builder("morton test", "test", {}, layout);
  for (const Vec3d& c : centres) {
    const double row[4] = {c.x, c.y, c.z, 0.25};
    builder.add(row, 0.25, nullptr, RecordRef::line(builder.records_seen() + 1));
  }
  return std::move(builder).finish();
}

TEST(MortonOrder, CodesInterleaveTheAxesXLowest) {
  EXPECT_EQ(morton_code(0, 0, 0), 0u);
  EXPECT_EQ(morton_code(1, 0, 0), 1u);
  EXPECT_EQ(morton_code(0, 1, 0), 2u);
  EXPECT_EQ(morton_code(0, 0, 1), 4u);
  EXPECT_EQ(morton_code(3, 0, 0), 0b1001u);
  EXPECT_EQ(morton_code(2, 1, 3), 0b101'110u);  // bit 1 of x, y, z above bit 0 of x, y, z
  EXPECT_EQ(morton_code(1023, 1023, 1023), (1u << 30) - 1);
  EXPECT_EQ(morton_code(1024, 0, 0), 0u);  // only the low 10 bits
}

TEST(MortonOrder, RunsOfEightAreBlocksOfNeighboursInAnyListedOrder) {
  // An 8x8x8 lattice of spacing 1, listed in a shuffled order.
  std::vector<Vec3d> centres;
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i) centres.emplace_back(i, j, k);
  Rng rng(7, 0);
  for (std::size_t k = centres.size() - 1; k > 0; --k) std::swap(centres[k], centres[rng.uniform_below(static_cast<std::uint32_t>(k + 1))]);
  const Scene scene = spheres(centres);
  EmbreeDevice device;
  const SphereBvh bvh(device, scene, CropSelection::all(scene.size()));
  const std::vector<std::uint32_t> order = morton_order(bvh);
  std::vector<std::uint32_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::uint32_t> every(scene.size());
  std::iota(every.begin(), every.end(), 0u);
  ASSERT_EQ(sorted, every);  // each primitive once
  for (std::size_t run = 0; run < order.size(); run += 8) {
    Bounds3f block;
    for (std::size_t k = run; k < run + 8; ++k) block.extend(bvh.centre(order[k]));
    EXPECT_EQ(block.hi - block.lo, Vec3f(1, 1, 1)) << "run " << run / 8;
  }
}

TEST(MortonOrder, FlatCoincidentFarAndSingleScenesAreOrderedToo) {
  EmbreeDevice device;
  // A plane (z constant: no extent), coincident centres (ties keep the primitive order) and a
  // lattice far from the origin.
  for (const Vec3d offset : {Vec3d(0, 0, 0), Vec3d(1e7, -1e7, 1e7)}) {
    std::vector<Vec3d> centres;
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) centres.push_back(offset + Vec3d(i, j, 0));
    centres.push_back(offset);
    centres.push_back(offset);
    const Scene scene = spheres(centres);
    const SphereBvh bvh(device, scene, CropSelection::all(scene.size()));
    const std::vector<std::uint32_t> order = morton_order(bvh);
    ASSERT_EQ(order.size(), scene.size());
    EXPECT_EQ(std::vector<std::uint32_t>(order.begin(), order.begin() + 3), (std::vector<std::uint32_t>{0, 16, 17}));
    Bounds3f first_four;
    for (std::size_t k = 3; k < 6; ++k) first_four.extend(bvh.centre(order[k]));
    first_four.extend(bvh.centre(order[0]));
    EXPECT_EQ(first_four.hi - first_four.lo, Vec3f(1, 1, 0));
  }
  const Scene one = spheres({{5, 5, 5}});
  const SphereBvh bvh(device, one, CropSelection::all(1));
  EXPECT_EQ(morton_order(bvh), std::vector<std::uint32_t>{0});
}

}  // namespace
}  // namespace vicinity
