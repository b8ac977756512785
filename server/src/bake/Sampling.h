// Sampling for the bake: an orthonormal basis around a normal, and cosine-distributed directions
// over its hemisphere from two numbers in [0, 1), so a texel's visibility is the plain mean of
// its rays with no cosine factor afterwards.
#pragma once

#include <cmath>
#include <numbers>

#include "math/Vec3.h"

namespace vicinity {

// Tangents t, b with (t, b, n) orthonormal: Duff et al., "Building an Orthonormal Basis,
// Revisited" (JCGT 2017), branch-free and stable for every unit n.
inline void orthonormal_basis(const Vec3d& n, Vec3d& t, Vec3d& b) {
  const double sign = std::copysign(1.0, n.z);
  const double a = -1.0 / (sign + n.z);
  const double c = n.x * n.y * a;
  t = {1.0 + sign * n.x * n.x * a, sign * c, -sign * n.x};
  b = {c, sign + n.y * n.y * a, -n.y};
}

// Malley's method: a uniform point on the unit disc lifted onto the hemisphere around n.
// The angle's sine and cosine in single precision: directions need no more, and they are the
// bake's most frequent transcendental call.
inline Vec3d cosine_direction(const Vec3d& n, const Vec3d& t, const Vec3d& b, double r1, double r2) {
  const float phi = 2.f * std::numbers::pi_v<float> * static_cast<float>(r1);
  const double s = std::sqrt(r2);
  const double z = std::sqrt(std::max(0.0, 1.0 - r2));
  return t * (s * static_cast<double>(std::cos(phi))) + b * (s * static_cast<double>(std::sin(phi))) + n * z;
}

}  // namespace vicinity
