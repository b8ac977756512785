// Sine and cosine without calls or branches, for loops that must vectorise. libm's sinf/cosf
// are calls the compiler cannot vectorise, and the bake evaluates three sine/cosine pairs per ray
// (its origin's longitude and latitude, its direction's angle), which dominated its profile.
#pragma once

namespace vicinity {

// sin(x) and cos(x) for x in [-pi, pi], in single precision: Taylor polynomials of the half
// angle (|x/2| <= pi/2, truncation below 6e-8), then the double-angle formulas. The absolute
// error is below 5e-7 over the range (tested against std::sin/std::cos); outside it, the result
// is meaningless.
inline void sincos_pi(float x, float& s, float& c) {
  const float h = 0.5f * x, h2 = h * h;
  const float sin_h =
      h * (1.f + h2 * (-1.f / 6 + h2 * (1.f / 120 + h2 * (-1.f / 5040 + h2 * (1.f / 362880 + h2 * (-1.f / 39916800))))));
  const float cos_h =
      1.f + h2 * (-0.5f + h2 * (1.f / 24 + h2 * (-1.f / 720 + h2 * (1.f / 40320 + h2 * (-1.f / 3628800 + h2 * (1.f / 479001600))))));
  s = 2.f * sin_h * cos_h;
  c = (cos_h - sin_h) * (cos_h + sin_h);
}

}  // namespace vicinity
