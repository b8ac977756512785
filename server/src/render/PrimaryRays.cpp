#include "render/PrimaryRays.h"

#include <algorithm>
#include <limits>

#include "math/Rng.h"

namespace vicinity {

namespace {

// Slab test in double; [t0, t1] is the part of the ray (t >= 0) inside the box.
bool clip_to_box(const Vec3d& o, const Vec3d& d, const Bounds3d& box, double& t0, double& t1) {
  t0 = 0.0;
  t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < box.lo[a] || o[a] > box.hi[a]) return false;
      continue;
    }
    const double inv = 1.0 / d[a];
    double ta = (box.lo[a] - o[a]) * inv, tb = (box.hi[a] - o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

PrimaryRays::PrimaryRays(const Camera& camera, const SphereBvh& bvh, int factor, int sample_width, std::uint64_t seed)
    : camera_(camera), shift_(bvh.scene().origin()), empty_(bvh.size() == 0), factor_(factor),
      sample_width_(sample_width), seed_(seed) {
  const Bounds3d box(Vec3d(bvh.local_bounds().lo), Vec3d(bvh.local_bounds().hi));
  // Rays start a little outside the box (never inside a sphere), the margin relative to the box.
  const double margin = 1e-3 * std::max(box.diagonal(), 1e-30);
  box_ = Bounds3d(box.lo - Vec3d(margin, margin, margin), box.hi + Vec3d(margin, margin, margin));
  const Vec3d eye = camera.params().eye - shift_;
  rebase_ = length(eye - box.centre()) > 4.0 * std::max(box.diagonal(), 1e-30);
  if (bvh.has_surface_scene())
    start_outside_ = rebase_ || (!camera.orthographic() && !bvh.inside_any(Vec3f(eye)));
}

void PrimaryRays::position(int sx, int sy, double& px, double& py) const {
  if (factor_ == 1) {
    px = sx + 0.5;
    py = sy + 0.5;
    return;
  }
  Rng rng(seed_, static_cast<std::uint64_t>(sy) * static_cast<std::uint64_t>(sample_width_) + static_cast<std::uint64_t>(sx));
  px = (sx + rng.uniform_double()) / factor_;
  py = (sy + rng.uniform_double()) / factor_;
}

bool PrimaryRays::ray(int sx, int sy, Vec3d& origin, Vec3d& direction, double& start) const {
  if (empty_) return false;
  double px, py, t_out;
  position(sx, sy, px, py);
  Vec3d o;
  camera_.ray(px, py, shift_, o, direction);
  if (!rebase_) {
    origin = o;
    start = 0.0;
    return true;
  }
  if (!clip_to_box(o, direction, box_, start, t_out)) return false;
  origin = o + direction * start;  // re-based next to the data: float from here on is enough
  return true;
}

}  // namespace vicinity
