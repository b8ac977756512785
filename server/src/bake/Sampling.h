// Sampling for the bake: an orthonormal basis around a normal, and cosine-distributed directions
// over its hemisphere from two numbers in [0, 1), so a texel's visibility is the plain mean of
// its rays with no cosine factor afterwards. Single precision, no calls and no branches (only
// selects), so the bake's loop over a texel's samples vectorises: a direction needs no more than
// float, and these run once per ray.
#pragma once

#include <cmath>
#include <numbers>

#include "math/FastTrig.h"
#include "math/Vec3.h"

namespace vicinity {

// Tangents t, b with (t, b, n) orthonormal: Duff et al., "Building an Orthonormal Basis,
// Revisited" (JCGT 2017), branch-free and stable for every unit n (|sign + n.z| >= 1).
inline void orthonormal_basis(const Vec3f& n, Vec3f& t, Vec3f& b) {
  const float sign = std::copysign(1.f, n.z);
  const float a = -1.f / (sign + n.z);
  const float c = n.x * n.y * a;
  t = {1.f + sign * n.x * n.x * a, sign * c, -sign * n.x};
  b = {c, sign + n.y * n.y * a, -n.y};
}

// Shirley and Chiu's concentric map of the unit square onto the unit disc (as in pbrt-v4's
// SampleUniformDiskConcentric): area-preserving and of low distortion, so a jittered pattern on
// the square stays stratified on the disc. The angle stays within +-pi/4 of an axis, where
// sincos_pi is accurate. The case split is arithmetic with a 0/1 weight: GCC does not vectorise
// the loop when it is written as selects.
inline void concentric_disc(float r1, float r2, float& x, float& y) {
  const float a = 2.f * r1 - 1.f, b = 2.f * r2 - 1.f;
  const float m = static_cast<float>(std::abs(a) > std::abs(b));  // 1: nearer the x axis
  const float radius = m * a + (1.f - m) * b;
  const float numerator = m * b + (1.f - m) * a;
  const float denominator = radius + static_cast<float>(radius == 0.f);  // radius 0: a = b = 0
  float s, c;
  sincos_pi(0.25f * std::numbers::pi_v<float> * (numerator / denominator), s, c);
  x = radius * (m * c + (1.f - m) * s);
  y = radius * (m * s + (1.f - m) * c);
}

// Malley's method: a uniform point on the unit disc lifted onto the hemisphere around n gives a
// cosine-distributed direction.
inline Vec3f cosine_direction(const Vec3f& n, const Vec3f& t, const Vec3f& b, float r1, float r2) {
  float x, y;
  concentric_disc(r1, r2, x, y);
  const float z = std::sqrt(std::max(0.f, 1.f - x * x - y * y));
  return t * x + b * y + n * z;
}

}  // namespace vicinity
