// Bounds3<T>: an axis-aligned box. Default-constructed bounds are empty (lo > hi) so that
// extending them by the first point yields exactly that point.
#pragma once

#include <limits>

#include "math/Vec3.h"

namespace vicinity {

template <typename T>
struct Bounds3 {
  Vec3<T> lo{std::numeric_limits<T>::max(), std::numeric_limits<T>::max(), std::numeric_limits<T>::max()};
  Vec3<T> hi{std::numeric_limits<T>::lowest(), std::numeric_limits<T>::lowest(),
             std::numeric_limits<T>::lowest()};

  constexpr Bounds3() = default;
  constexpr Bounds3(const Vec3<T>& lo_, const Vec3<T>& hi_) : lo(lo_), hi(hi_) {}

  constexpr bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  constexpr void extend(const Vec3<T>& p) { lo = min(lo, p); hi = max(hi, p); }
  constexpr void extend(const Bounds3& b) { lo = min(lo, b.lo); hi = max(hi, b.hi); }
  constexpr Vec3<T> extent() const { return hi - lo; }
  constexpr Vec3<T> centre() const { return (lo + hi) * T(0.5); }
  constexpr bool contains(const Vec3<T>& p) const {
    return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z && p.z <= hi.z;
  }
  T diagonal() const { return length(extent()); }
};

using Bounds3f = Bounds3<float>;
using Bounds3d = Bounds3<double>;

}  // namespace vicinity
