#include "bake/NeighbourCulling.h"

#include <algorithm>
#include <cmath>

#include "base/CpuDispatch.h"

namespace vicinity {

void NearNeighbours::gather(const SphereGrid& grid, const SphereBvh& bvh, std::uint32_t prim, float reach) {
  grid.neighbours(prim, reach, ids_);
  // Those that cover the most sky first (largest angular radius seen from the centre), so the
  // test of a texel whose rays are all blocked stops early. A total order (ties by index), so
  // the result does not depend on the order the grid lists them in.
  const Vec3f centre = bvh.centre(prim);
  const auto covers_more = [&](std::uint32_t a, std::uint32_t b) {
    const float sa = bvh.radius(a) / std::max(length(bvh.centre(a) - centre), 1e-30f);
    const float sb = bvh.radius(b) / std::max(length(bvh.centre(b) - centre), 1e-30f);
    return sa != sb ? sa > sb : a < b;
  };
  // Where thousands overlap (a radius far too large for the data), only the kMaxNeighbours that
  // cover the most sky are kept: a texel then costs O(kMaxNeighbours) here, and Embree answers
  // the rays they miss (exactly: culling only ever answers rays early).
  if (ids_.size() > kMaxNeighbours) {
    std::nth_element(ids_.begin(), ids_.begin() + kMaxNeighbours, ids_.end(), covers_more);
    ids_.resize(kMaxNeighbours);
  }
  std::sort(ids_.begin(), ids_.end(), covers_more);
  for (std::vector<float>* v : {&cx_, &cy_, &cz_, &radius_, &ux_, &uy_, &uz_, &distance_}) v->clear();
  for (std::uint32_t k : ids_) {
    const Vec3f c = bvh.centre(k), d = c - centre;
    const float distance = length(d);
    const Vec3f u = distance > 0.f ? d / distance : Vec3f(0, 0, 1);
    cx_.push_back(c.x), cy_.push_back(c.y), cz_.push_back(c.z), radius_.push_back(bvh.radius(k));
    ux_.push_back(u.x), uy_.push_back(u.y), uz_.push_back(u.z), distance_.push_back(distance);
  }
  keep_.resize(ids_.size());
  all_selected_ = false;
}

void NearNeighbours::select_all() {
  if (all_selected_) return;
  x_ = cx_, y_ = cy_, z_ = cz_;
  r2_.resize(radius_.size());
  for (std::size_t k = 0; k < radius_.size(); ++k) r2_[k] = radius_[k] * radius_[k];
  all_selected_ = true;
}

namespace {

// The highest a neighbour's centre D rises above a tangent plane of the texel: max over normals
// n in the cone of D.n - lift, with D.n at most |D| cos(max(0, gamma - half angle)). A neighbour
// is kept unless its top lies below every tangent plane by more than float rounding. A free
// function of restrict pointers and a blend instead of a select, so GCC 12 vectorises it.
void keep_above_tangent_planes(std::size_t n, const float* __restrict ux, const float* __restrict uy, const float* __restrict uz,
                               const float* __restrict distance, const float* __restrict radius, float ax, float ay, float az,
                               float cos_half_angle, float sin_half_angle, float lift, std::int32_t* __restrict keep) {
  const float slack = 1e-4f * lift;
  for (std::size_t k = 0; k < n; ++k) {
    const float cos_gamma = ux[k] * ax + uy[k] * ay + uz[k] * az;
    const float sin_gamma = std::sqrt(std::max(0.f, 1.f - cos_gamma * cos_gamma));
    const float tilted = distance[k] * (cos_gamma * cos_half_angle + sin_gamma * sin_half_angle);
    const float inside_cone = static_cast<float>(cos_gamma >= cos_half_angle);
    const float highest = inside_cone * distance[k] + (1.f - inside_cone) * tilted;
    keep[k] = static_cast<std::int32_t>(highest - lift + radius[k] >= -slack);
  }
}

}  // namespace

void NearNeighbours::select_for_texel(const Vec3f& axis, float cos_half_angle, float sin_half_angle, float lift) {
  all_selected_ = false;
  const std::size_t n = ids_.size();
  std::int32_t* keep = keep_.data();
  keep_above_tangent_planes(n, ux_.data(), uy_.data(), uz_.data(), distance_.data(), radius_.data(), axis.x, axis.y, axis.z,
                            cos_half_angle, sin_half_angle, lift, keep);
  x_.clear(), y_.clear(), z_.clear(), r2_.clear();
  for (std::size_t k = 0; k < n; ++k) {
    if (!keep[k]) continue;
    x_.push_back(cx_[k]), y_.push_back(cy_[k]), z_.push_back(cz_[k]), r2_.push_back(radius_[k] * radius_[k]);
  }
}

namespace {

// One neighbour against rays [first, last); a template so the unbounded loop has no square root
// and neither has a branch.
template <bool kBounded>
[[gnu::always_inline]] inline void mark_blocked_by(float cx, float cy, float cz, float r2, const TexelRays& rays, int first, int last, float t_max,
                     std::int32_t* __restrict blocked) {
  const float* __restrict ox = rays.ox.data();
  const float* __restrict oy = rays.oy.data();
  const float* __restrict oz = rays.oz.data();
  const float* __restrict dx = rays.dx.data();
  const float* __restrict dy = rays.dy.data();
  const float* __restrict dz = rays.dz.data();
  for (int k = first; k < last; ++k) {
    const float fx = ox[k] - cx, fy = oy[k] - cy, fz = oz[k] - cz;
    const float b = fx * dx[k] + fy * dy[k] + fz * dz[k];  // < 0: the centre is ahead
    const float px = fx - b * dx[k], py = fy - b * dy[k], pz = fz - b * dz[k];
    const float perp2 = px * px + py * py + pz * pz;
    const float inside = fx * fx + fy * fy + fz * fz - r2;
    std::int32_t hit = static_cast<std::int32_t>(b < 0.f) & static_cast<std::int32_t>(perp2 < r2);
    if constexpr (kBounded) hit &= static_cast<std::int32_t>(-b - std::sqrt(std::max(0.f, r2 - perp2)) <= t_max);
    blocked[k] |= static_cast<std::int32_t>(inside < 0.f) | hit;
  }
}

}  // namespace

VICINITY_X86_64_V3_CLONES void NearNeighbours::mark_blocked(const TexelRays& rays, int first, int last,
                                                           std::optional<float> tfar, std::int32_t* blocked) const {
  for (int k = first; k < last; ++k) blocked[k] = 0;
  constexpr std::size_t kGroup = 4;  // neighbours between checks for "every ray blocked"
  for (std::size_t group = 0; group < x_.size(); group += kGroup) {
    for (std::size_t n = group; n < std::min(x_.size(), group + kGroup); ++n) {
      if (tfar) mark_blocked_by<true>(x_[n], y_[n], z_[n], r2_[n], rays, first, last, *tfar, blocked);
      else mark_blocked_by<false>(x_[n], y_[n], z_[n], r2_[n], rays, first, last, 0.f, blocked);
    }
    std::int32_t all = 1;
    for (int k = first; k < last; ++k) all &= static_cast<std::int32_t>(blocked[k] != 0);
    if (all) return;
  }
}

}  // namespace vicinity
