// Synthetic scenes (`vicinity gen`): the benchmark workloads of the 2004 thesis and small exact
// scenes whose images and occlusion the tests can compute by hand. All are deterministic in seed.
//   cylinder  touching spheres on a cubic lattice inside a cylinder (MPM-like), about N particles
//   fireball  a ball of spheres on a jittered cubic lattice (overlapping neighbours), about N
//   random    N spheres uniformly in the unit cube (radius 0.004 unless given)
//   sphere    one sphere at the offset (radius 1 unless given)
//   pair      two spheres on the x axis, `distance` apart (3 unless given: a gap of 1)
//   overlap   two overlapping spheres, `distance` apart (1 unless given; must be < 2 radius)
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "math/Vec3.h"
#include "scene/Scene.h"

namespace vicinity {

enum class GeneratorKind { Cylinder, Fireball, Random, Sphere, Pair, Overlap };

struct GeneratorParams {
  std::uint64_t count = 100000;
  std::optional<double> radius;    // default depends on the kind
  std::optional<double> distance;  // pair / overlap: distance between the centres
  std::uint64_t seed = 1;
  Vec3d offset{0, 0, 0};           // added to every position (far-from-origin tests)
};

std::optional<GeneratorKind> generator_from_name(std::string_view name);
inline constexpr std::string_view kGeneratorNames = "cylinder, fireball, random, sphere, pair, overlap";

// Throws InputError for parameters that make no scene (count 0, radius <= 0, overlap apart).
Scene generate(GeneratorKind kind, const GeneratorParams& params);

}  // namespace vicinity
