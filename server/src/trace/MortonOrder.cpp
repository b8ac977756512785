#include "trace/MortonOrder.h"

#include <algorithm>
#include <cmath>

namespace vicinity {

namespace {
// The low 10 bits of v spread to every third bit.
std::uint32_t spread_bits(std::uint32_t v) {
  v &= 0x3ffu;
  v = (v | (v << 16)) & 0x030000ffu;
  v = (v | (v << 8)) & 0x0300f00fu;
  v = (v | (v << 4)) & 0x030c30c3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}
}  // namespace

std::uint32_t morton_code(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  return spread_bits(x) | (spread_bits(y) << 1) | (spread_bits(z) << 2);
}

std::vector<std::uint32_t> morton_order(const SphereBvh& bvh) {
  const std::size_t n = bvh.size();
  const Bounds3f& b = bvh.local_bounds();
  // Cells of the grid per unit length on each axis; a flat axis gets cell 0 throughout.
  const auto scale = [](float lo, float hi) {
    const double extent = static_cast<double>(hi) - static_cast<double>(lo);
    return extent > 0 && std::isfinite(extent) ? 1023.0 / extent : 0.0;
  };
  const double sx = scale(b.lo.x, b.hi.x), sy = scale(b.lo.y, b.hi.y), sz = scale(b.lo.z, b.hi.z);
  const auto cell = [](float v, float lo, double s) {
    const double c = (static_cast<double>(v) - static_cast<double>(lo)) * s;
    return static_cast<std::uint32_t>(std::clamp(c, 0.0, 1023.0));  // also maps NaN to 0
  };
  std::vector<std::uint64_t> keyed(n);  // code in the high half, primitive in the low: one sort, ties by primitive
  for (std::uint32_t p = 0; p < n; ++p) {
    const Vec3f c = bvh.centre(p);
    const std::uint32_t code = morton_code(cell(c.x, b.lo.x, sx), cell(c.y, b.lo.y, sy), cell(c.z, b.lo.z, sz));
    keyed[p] = (static_cast<std::uint64_t>(code) << 32) | p;
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = static_cast<std::uint32_t>(keyed[k]);
  return order;
}

}  // namespace vicinity
