#include "trace/SphereGrid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "scene/Generators.h"

namespace vicinity {
namespace {

EmbreeDevice& device() {
  static EmbreeDevice d;
  return d;
}

TEST(SphereGrid, InsideOverlappingNeighbourOnlyAndNeverSelf) {
  GeneratorParams p;
  p.distance = 1.0;  // two unit spheres overlapping: centres at x = -0.5 and 0.5
  const Scene s = generate(GeneratorKind::Overlap, p);
  const SphereBvh bvh(device(), s, CropSelection::all(s.size()));
  const SphereGrid grid(bvh);
  EXPECT_TRUE(grid.inside_another({0.2f, 0, 0}, 0));    // in both: inside sphere 1, asked for 0
  EXPECT_FALSE(grid.inside_another({-1.2f, 0, 0}, 0));  // only in sphere 0 itself
  EXPECT_FALSE(grid.inside_another({0, 3, 0}, 0));      // in neither
  EXPECT_TRUE(grid.inside_another({-0.2f, 0.1f, 0}, 1));
}

TEST(SphereGrid, TouchingSpheresDoNotContainTheirContactPoint) {
  GeneratorParams p;
  p.distance = 2.0;
  const Scene s = generate(GeneratorKind::Pair, p);
  const SphereBvh bvh(device(), s, CropSelection::all(s.size()));
  const SphereGrid grid(bvh);
  EXPECT_FALSE(grid.inside_another({0, 0, 0}, 0));
  EXPECT_FALSE(grid.inside_another({0, 0, 0}, 1));
}

TEST(SphereGrid, ManySpheresAgreeWithBruteForce) {
  GeneratorParams p;
  p.count = 3000;
  const Scene s = generate(GeneratorKind::Fireball, p);  // jittered lattice: many overlaps
  const SphereBvh bvh(device(), s, CropSelection::all(s.size()));
  const SphereGrid grid(bvh);
  int disagreements = 0, insides = 0;
  for (std::uint32_t k = 0; k < 200; ++k) {
    const Vec3f q = bvh.centre(k) + Vec3f(bvh.radius(k), 0, 0);  // a point on sphere k
    bool brute = false;
    for (std::uint32_t o = 0; o < bvh.size(); ++o) {
      if (o == k) continue;
      const Vec3f d = q - bvh.centre(o);
      const double lim = bvh.radius(o) * (1.0 - 1e-6);
      brute = brute || dot(d, d) < lim * lim;
    }
    disagreements += brute != grid.inside_another(q, k);
    insides += brute;
  }
  EXPECT_EQ(disagreements, 0);
  EXPECT_GT(insides, 10);
}

// Neighbour lists against brute force, for a normal fireball and for spheres so large that each
// spans many cells and overlaps every other: each neighbour once, none missing, never self.
TEST(SphereGrid, NeighboursAgreeWithBruteForceAndListEachOnce) {
  for (const double radius : {0.0, 0.5}) {
    GeneratorParams p;
    p.count = 2000;
    if (radius > 0) p.radius = radius;
    const Scene s = generate(radius > 0 ? GeneratorKind::Random : GeneratorKind::Fireball, p);
    const SphereBvh bvh(device(), s, CropSelection::all(s.size()));
    const SphereGrid grid(bvh);
    std::vector<std::uint32_t> out;
    for (std::uint32_t k = 0; k < 50; ++k) {
      const float reach = 2.f * bvh.radius(k);
      grid.neighbours(k, reach, out);
      std::vector<std::uint32_t> brute;
      for (std::uint32_t o = 0; o < bvh.size(); ++o) {
        const Vec3f d = bvh.centre(o) - bvh.centre(k);
        const float limit = bvh.radius(k) + bvh.radius(o) + reach;
        if (o != k && dot(d, d) < limit * limit) brute.push_back(o);
      }
      std::sort(out.begin(), out.end());
      ASSERT_EQ(out, brute) << "radius " << radius << ", sphere " << k;
    }
    if (radius > 0) {
      EXPECT_GT(out.size(), 1000u);  // they do overlap by the thousand
    }
  }
}

}  // namespace
}  // namespace vicinity
