// The bilinear lookup of a res x res latitude/longitude texture (textures/UvMapping.h), wrapped
// in u and clamped in v, with texel centres at ((i + 0.5) / res, (j + 0.5) / res): the one
// definition TextureSet, its builder's error check and the live bake's textures share, so every
// texture is read with the same float operations.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace vicinity::bilinear {

inline float blend(float a, float b, float c, float d, float fx, float fy) {
  const float top = a + (b - a) * fx, bottom = c + (d - c) * fx;
  return top + (bottom - top) * fy;
}

// Where a coordinate (u or v) lands in an r-texel axis: the two texels and the weight of the second.
struct Tap {
  int i0, i1;
  float w;
};
inline Tap tap_wrapped(float u, int r) {
  const float x = u * r - 0.5f, fx0 = std::floor(x);
  int i0 = static_cast<int>(fx0) % r;
  if (i0 < 0) i0 += r;
  return {i0, i0 + 1 == r ? 0 : i0 + 1, x - fx0};
}
inline Tap tap_clamped(float v, int r) {
  const float y = v * r - 0.5f, fy0 = std::floor(y);
  return {std::clamp(static_cast<int>(fy0), 0, r - 1), std::clamp(static_cast<int>(fy0) + 1, 0, r - 1), y - fy0};
}

// The texture's value at (u, v), with texel(k) the value of texel k = j * res + i.
template <class Texel>
float lookup_with(const Texel& texel, int res, float u, float v) {
  if (res == 1) return static_cast<float>(texel(0));
  const Tap x = tap_wrapped(u, res), y = tap_clamped(v, res);
  const int r0 = y.i0 * res, r1 = y.i1 * res;
  return blend(static_cast<float>(texel(r0 + x.i0)), static_cast<float>(texel(r0 + x.i1)), static_cast<float>(texel(r1 + x.i0)),
               static_cast<float>(texel(r1 + x.i1)), x.w, y.w);
}

// The texture's value at (u, v), in 8-bit units.
inline float lookup8(const std::uint8_t* texels, int res, float u, float v) {
  return lookup_with([texels](int k) { return texels[k]; }, res, u, v);
}

// The texels a lookup at (u, v) reads, as the one its footprint starts at: (i0, j0) of the
// taps, as j0 * res + i0. footprint_texels() gives them back (with j0's row repeated where v
// clamps at a pole: a superset, never fewer).
inline int footprint_base(int res, float u, float v) {
  if (res == 1) return 0;
  return tap_clamped(v, res).i0 * res + tap_wrapped(u, res).i0;
}
struct Footprint {
  int texels[4];
};
inline Footprint footprint_texels(int res, int base) {
  const int i0 = base % res, j0 = base / res;
  const int i1 = i0 + 1 == res ? 0 : i0 + 1, j1 = std::min(j0 + 1, res - 1);
  return {{j0 * res + i0, j0 * res + i1, j1 * res + i0, j1 * res + i1}};
}

}  // namespace vicinity::bilinear
