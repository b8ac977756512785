#include "scene/RadiusEstimate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "math/Rng.h"

namespace vicinity {
namespace {

struct Points {
  std::vector<float> x, y, z;
  void add(double px, double py, double pz) {
    x.push_back(static_cast<float>(px));
    y.push_back(static_cast<float>(py));
    z.push_back(static_cast<float>(pz));
  }
  RadiusEstimate estimate() const { return estimate_radius(x, y, z); }
};

TEST(RadiusEstimate, CubicLatticeGivesHalfTheSpacing) {
  Points p;
  for (int k = 0; k < 30; ++k)
    for (int j = 0; j < 30; ++j)
      for (int i = 0; i < 30; ++i) p.add(0.1 * i, 0.1 * j, 0.1 * k);
  EXPECT_NEAR(p.estimate().radius, 0.05, 1e-5);
}

TEST(RadiusEstimate, PlanarLatticeWorksDespiteZeroThickness) {
  Points p;
  for (int j = 0; j < 200; ++j)
    for (int i = 0; i < 200; ++i) p.add(0.5 * i, 0.5 * j, 7.0);
  EXPECT_NEAR(p.estimate().radius, 0.25, 1e-5);
}

TEST(RadiusEstimate, CoincidentPointsAreNotNeighbours) {
  Points p;
  for (int i = 0; i < 50; ++i) {
    p.add(3.0 * i, 0, 0);
    p.add(3.0 * i, 0, 0);  // duplicates must not drive the estimate to zero
  }
  EXPECT_NEAR(p.estimate().radius, 1.5, 1e-5);
}

TEST(RadiusEstimate, RandomPointsMatchTheoreticalMeanSpacing) {
  // Poisson points of density n: mean nearest-neighbour distance = 0.55396 n^(-1/3).
  Points p;
  Rng rng(3, 0);
  const int n = 200000;
  for (int i = 0; i < n; ++i) p.add(rng.uniform_double(), rng.uniform_double(), rng.uniform_double());
  const double expected = 0.5 * 0.55396 * std::cbrt(1.0 / n);
  EXPECT_NEAR(p.estimate().radius, expected, 0.03 * expected);  // boundary effects and sampling: 3%
}

TEST(RadiusEstimate, DegenerateInputsStayFinitePositive) {
  Points one;
  one.add(1, 2, 3);
  EXPECT_GT(one.estimate().radius, 0.f);
  Points same;
  for (int i = 0; i < 10; ++i) same.add(1, 1, 1);
  const float r = same.estimate().radius;
  EXPECT_TRUE(std::isfinite(r));
  EXPECT_GT(r, 0.f);
}

}  // namespace
}  // namespace vicinity
