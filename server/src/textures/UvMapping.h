// The one latitude/longitude parameterisation of a particle's sphere, shared by the bake and the
// render-time lookup so texture files are interchangeable. For a unit direction d from the
// centre: theta = acos(d.z), phi = atan2(d.y, d.x) in [0, 2 pi), u = phi / (2 pi) (longitude,
// wraps), v = theta / pi (latitude, from +z). Texel (i, j) of a res x res texture covers
// u in [i/res, (i+1)/res) and v in [j/res, (j+1)/res), and is stored at j * res + i.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

#include "math/FastTrig.h"
#include "math/Vec3.h"

namespace vicinity {

template <typename T>
struct Uv {
  T u, v;
};

// `d` unit length. u in [0, 1), v in [0, 1]; the poles (d = +-z) map to u = 0.
template <typename T>
Uv<T> uv_of_direction(const Vec3<T>& d) {
  constexpr T two_pi = T(2) * std::numbers::pi_v<T>;
  T phi = std::atan2(d.y, d.x);
  if (phi < T(0)) phi += two_pi;
  T u = phi / two_pi;
  if (!(u < T(1))) u = T(0);  // phi rounded up to 2 pi
  const T v = std::acos(std::clamp(d.z, T(-1), T(1))) / std::numbers::pi_v<T>;
  return {u, v};
}

// The inverse: the unit direction of (u, v).
template <typename T>
Vec3<T> direction_of_uv(T u, T v) {
  const T phi = T(2) * std::numbers::pi_v<T> * u, theta = std::numbers::pi_v<T> * v;
  const T s = std::sin(theta);
  return {s * std::cos(phi), s * std::sin(phi), std::cos(theta)};
}

// The same as direction_of_uv<float>, without calls or branches (math/FastTrig.h), so the bake's
// loop over a texel's samples vectorises; within 1e-6 of it (tested).
inline Vec3f direction_of_uv_fast(float u, float v) {
  constexpr float pi = std::numbers::pi_v<float>;
  float sp, cp, st, ct;
  sincos_pi(2.f * pi * u - pi, sp, cp);  // phi - pi: sin(phi) = -sp, cos(phi) = -cp
  sincos_pi(pi * v - 0.5f * pi, st, ct);  // theta - pi/2: sin(theta) = ct, cos(theta) = -st
  return {-ct * cp, -ct * sp, -st};
}

// Texel indices (i, j) containing (u, v) in a res x res texture.
template <typename T>
void texel_of_uv(const Uv<T>& uv, int res, int& i, int& j) {
  i = std::clamp(static_cast<int>(uv.u * res), 0, res - 1);
  j = std::clamp(static_cast<int>(uv.v * res), 0, res - 1);
}

}  // namespace vicinity
