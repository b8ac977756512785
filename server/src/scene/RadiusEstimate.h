// The radius given to particles of a file that has none (and no --radius): half the mean
// nearest-neighbour distance, so that neighbours on average just touch, which is how such data
// (MD atoms, MPM material points) is usually drawn. Measured on a deterministic sample of up to
// 10,000 particles with a uniform grid over all of them; coincident points are not neighbours.
#pragma once

#include <span>
#include <string>

namespace vicinity {

struct RadiusEstimate {
  float radius = 1.f;
  std::string method;  // how it was found, for the scene's notes
};

RadiusEstimate estimate_radius(std::span<const float> x, std::span<const float> y, std::span<const float> z);

}  // namespace vicinity
