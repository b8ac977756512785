#include "trace/HiddenSpheres.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "math/Rng.h"

namespace vicinity {
namespace {

struct Sphere {
  float x, y, z, r;
};

std::vector<std::uint8_t> hidden_of(const std::vector<Sphere>& spheres) {
  std::vector<float> flat;
  for (const Sphere& s : spheres) flat.insert(flat.end(), {s.x, s.y, s.z, s.r});
  return find_hidden_spheres(flat, spheres.size());
}

// Sphere 0 of radius 1 at the origin, with neighbours of radius 1 at distance `d` along the
// given axes (+x, -x, +y, -y, +z, -z in that order).
std::vector<Sphere> star(float d, int axes) {
  std::vector<Sphere> s{{0, 0, 0, 1}};
  const float dirs[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int a = 0; a < axes; ++a) s.push_back({d * dirs[a][0], d * dirs[a][1], d * dirs[a][2], 1});
  return s;
}

TEST(HiddenSpheres, ASphereInsideALargerOneIsHiddenAndTheLargerIsNot) {
  const auto hidden = hidden_of({{0, 0, 0, 3}, {0.5f, 0, 0, 1}, {10, 0, 0, 1}});
  EXPECT_EQ(hidden, (std::vector<std::uint8_t>{0, 1, 0}));
}

TEST(HiddenSpheres, SixNeighboursRoundASphereHideItAndFiveDoNot) {
  // Each neighbour at 0.5 cuts a cap of cos = 0.25 (75.5 degrees): six of them, on the axes,
  // leave no direction uncovered (the farthest from every axis is 54.7 degrees away).
  const auto six = hidden_of(star(0.5f, 6));
  EXPECT_EQ(six[0], 1);
  for (std::size_t i = 1; i < six.size(); ++i) EXPECT_EQ(six[i], 0) << "neighbour " << i << " faces outwards";
  // Without the one on -z, the centre's -z pole is uncovered.
  EXPECT_EQ(hidden_of(star(0.5f, 5))[0], 0);
  // Farther out the caps shrink below 54.7 degrees: a gap round each (1,1,1) diagonal.
  EXPECT_EQ(hidden_of(star(1.2f, 6))[0], 0);
}

TEST(HiddenSpheres, CoincidentSpheresHideOnlyOneOfThem) {
  EXPECT_EQ(hidden_of({{1, 2, 3, 1}, {1, 2, 3, 1}}), (std::vector<std::uint8_t>{0, 1}));
  EXPECT_EQ(hidden_of({{1, 2, 3, 1}, {1, 2, 3, 1}, {1, 2, 3, 1}}), (std::vector<std::uint8_t>{0, 1, 1}));
}

TEST(HiddenSpheres, TouchingAndDegenerateSpheresStayVisible) {
  EXPECT_EQ(hidden_of({{0, 0, 0, 1}, {2, 0, 0, 1}}), (std::vector<std::uint8_t>{0, 0}));  // touching
  EXPECT_EQ(hidden_of({{0, 0, 0, 1}}), (std::vector<std::uint8_t>{0}));
  EXPECT_TRUE(hidden_of({}).empty());
  // A sphere exactly as large as the one it sits in, touching it inside: not strictly inside.
  EXPECT_EQ(hidden_of({{0, 0, 0, 2}, {1, 0, 0, 1}})[1], 0);
  // Zero radius: nothing to hide, nothing to trace differently.
  EXPECT_EQ(hidden_of({{0, 0, 0, 2}, {0, 0, 0, 0}})[1], 0);
}

// Every sphere found hidden really is: each of 2000 points spread over its surface lies inside
// another sphere. On a dense random cloud (the wrong-radius case) most spheres are hidden.
TEST(HiddenSpheres, EverySphereFoundHiddenIsCoveredAtEveryPointOfItsSurface) {
  Rng rng(7, 0);
  std::vector<Sphere> spheres;
  for (int i = 0; i < 2000; ++i)
    spheres.push_back({rng.uniform_float(), rng.uniform_float(), rng.uniform_float(), 0.05f + 0.25f * rng.uniform_float()});
  const auto hidden = hidden_of(spheres);
  std::size_t count = 0;
  constexpr int kPoints = 2000;
  const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    if (!hidden[i]) continue;
    ++count;
    const Sphere& s = spheres[i];
    for (int k = 0; k < kPoints; ++k) {
      const double z = 1 - 2 * (k + 0.5) / kPoints, rho = std::sqrt(1 - z * z), phi = golden * k;
      const double p[3] = {s.x + s.r * rho * std::cos(phi), s.y + s.r * rho * std::sin(phi), s.z + s.r * z};
      bool inside = false;
      for (std::size_t j = 0; j < spheres.size() && !inside; ++j) {
        if (j == i) continue;
        const double dx = p[0] - spheres[j].x, dy = p[1] - spheres[j].y, dz = p[2] - spheres[j].z;
        inside = dx * dx + dy * dy + dz * dz < double(spheres[j].r) * spheres[j].r;
      }
      ASSERT_TRUE(inside) << "sphere " << i << " found hidden, yet point " << k << " of its surface is in no other";
    }
  }
  EXPECT_GT(count, spheres.size() / 2);
  EXPECT_LT(count, spheres.size());  // the cloud's outer spheres are seen
}

TEST(HiddenSpheres, SurfaceCoveredAnswersForOneSphere) {
  const double c[3] = {0, 0, 0};
  std::vector<double> others;
  for (const Sphere& s : star(0.5f, 6))
    if (s.x != 0 || s.y != 0 || s.z != 0) others.insert(others.end(), {s.x, s.y, s.z, s.r});
  EXPECT_TRUE(surface_covered(c, 1.0, others));
  others.resize(others.size() - 4);
  EXPECT_FALSE(surface_covered(c, 1.0, others));
  EXPECT_FALSE(surface_covered(c, 1.0, {}));
}

}  // namespace
}  // namespace vicinity
