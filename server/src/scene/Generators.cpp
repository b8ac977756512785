#include "scene/Generators.h"

#include <cmath>
#include <numbers>

#include "base/InputError.h"
#include "math/Rng.h"
#include "scene/SceneBuilder.h"

namespace vicinity {

namespace {

SceneBuilder make_builder(std::string description, std::vector<std::string> attributes) {
  ColumnLayout layout;
  layout.has_radius = true;
  layout.attribute_names = std::move(attributes);
  return SceneBuilder(std::move(description), "generated", LoadOptions{}, std::move(layout));
}

void add(SceneBuilder& builder, const GeneratorParams& params, Vec3d p, double radius, std::initializer_list<float> attributes) {
  p += params.offset;
  const double position[3] = {p.x, p.y, p.z};
  builder.add(position, radius, attributes.begin(), RecordRef::line(builder.records_seen() + 1));
}

Scene cylinder(const GeneratorParams& params, const std::string& description) {
  // Unit height and diameter: pi/4 volume on a lattice of spacing a holds about pi/(4 a^3) points.
  const double a = std::cbrt(std::numbers::pi / (4.0 * static_cast<double>(params.count)));
  const double radius = params.radius.value_or(0.5 * a);
  const double R = 0.5;
  const int n_xy = static_cast<int>(std::floor(2 * R / a)), n_z = static_cast<int>(std::floor(1.0 / a));
  const double centre = 0.5 * n_xy;  // lattice symmetric about the axis
  SceneBuilder builder = make_builder(description, {"height", "radial"});
  for (int k = 0; k <= n_z; ++k)
    for (int j = 0; j <= n_xy; ++j)
      for (int i = 0; i <= n_xy; ++i) {
        const Vec3d p{(i - centre) * a, (j - centre) * a, k * a};
        const double rho = std::sqrt(p.x * p.x + p.y * p.y);
        if (rho > R) continue;
        add(builder, params, p, radius, {static_cast<float>(p.z), static_cast<float>(rho / R)});
      }
  return std::move(builder).finish();
}

Scene fireball(const GeneratorParams& params, const std::string& description) {
  const double R = 0.5;
  const double a = std::cbrt(4.0 / 3.0 * std::numbers::pi * R * R * R / static_cast<double>(params.count));
  const double radius = params.radius.value_or(0.5 * a);
  const int n = static_cast<int>(std::ceil(R / a));
  SceneBuilder builder = make_builder(description, {"temperature", "speed"});
  std::uint64_t cell = 0;
  for (int k = -n; k <= n; ++k)
    for (int j = -n; j <= n; ++j)
      for (int i = -n; i <= n; ++i, ++cell) {
        Rng rng(params.seed, cell);  // per lattice cell: independent of loop order
        const Vec3d jitter{rng.uniform_double() - 0.5, rng.uniform_double() - 0.5, rng.uniform_double() - 0.5};
        const Vec3d p = Vec3d(i, j, k) * a + jitter * (0.5 * a);
        const double rho = length(p) / R;
        if (rho > 1.0) continue;
        const double temperature = std::exp(-3.0 * rho * rho) * (0.8 + 0.2 * rng.uniform_double());
        add(builder, params, p, radius, {static_cast<float>(temperature), static_cast<float>(rho * (1.0 - rho) * 4.0)});
      }
  return std::move(builder).finish();
}

Scene random_box(const GeneratorParams& params, const std::string& description) {
  const double radius = params.radius.value_or(0.004);
  SceneBuilder builder = make_builder(description, {"value"});
  Rng rng(params.seed, 0);
  for (std::uint64_t i = 0; i < params.count; ++i) {
    const Vec3d p{rng.uniform_double(), rng.uniform_double(), rng.uniform_double()};
    add(builder, params, p, radius, {rng.uniform_float()});
  }
  return std::move(builder).finish();
}

Scene two_spheres(const GeneratorParams& params, const std::string& description, double default_distance) {
  const double radius = params.radius.value_or(1.0);
  const double d = params.distance.value_or(default_distance);
  if (!(d >= 0.0) || !std::isfinite(d)) throw InputError("--distance must be a non-negative number");
  SceneBuilder builder = make_builder(description, {"index"});
  add(builder, params, {-0.5 * d, 0, 0}, radius, {0.f});
  add(builder, params, {0.5 * d, 0, 0}, radius, {1.f});
  return std::move(builder).finish();
}

}  // namespace

std::optional<GeneratorKind> generator_from_name(std::string_view name) {
  if (name == "cylinder") return GeneratorKind::Cylinder;
  if (name == "fireball") return GeneratorKind::Fireball;
  if (name == "random") return GeneratorKind::Random;
  if (name == "sphere") return GeneratorKind::Sphere;
  if (name == "pair") return GeneratorKind::Pair;
  if (name == "overlap") return GeneratorKind::Overlap;
  return std::nullopt;
}

Scene generate(GeneratorKind kind, const GeneratorParams& params) {
  if (params.radius && !(std::isfinite(*params.radius) && *params.radius > 0))
    throw InputError("--radius must be a positive number");
  if (!is_finite(params.offset)) throw InputError("--offset must be finite");
  const bool counted = kind == GeneratorKind::Cylinder || kind == GeneratorKind::Fireball || kind == GeneratorKind::Random;
  if (counted && (params.count == 0 || params.count > 0xFFFFFFF0ull)) throw InputError("-n must be between 1 and 4294967280");
  static constexpr const char* kNames[] = {"cylinder", "fireball", "random", "sphere", "pair", "overlap"};
  std::string description = std::string("gen ") + kNames[static_cast<int>(kind)];
  if (counted) description += " -n " + std::to_string(params.count) + " --seed " + std::to_string(params.seed);
  switch (kind) {
    case GeneratorKind::Cylinder: return cylinder(params, description);
    case GeneratorKind::Fireball: return fireball(params, description);
    case GeneratorKind::Random: return random_box(params, description);
    case GeneratorKind::Sphere: {
      SceneBuilder builder = make_builder(description, {});
      add(builder, params, {0, 0, 0}, params.radius.value_or(1.0), {});
      return std::move(builder).finish();
    }
    case GeneratorKind::Pair: return two_spheres(params, description, 3.0);
    case GeneratorKind::Overlap: {
      const double radius = params.radius.value_or(1.0);
      if (params.distance && *params.distance >= 2 * radius)
        throw InputError("overlap: --distance must be below twice the radius (use 'pair' for separate spheres)");
      return two_spheres(params, description, radius);
    }
  }
  throw InputError("unknown generator");
}

}  // namespace vicinity
