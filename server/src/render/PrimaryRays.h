// PrimaryRays: the primary ray of each sample, exactly as the renderer traces it: the sample's
// image position (pixel centre, or jittered in its k x k cell from (seed, sample index)) and the
// camera ray in double precision in the scene's local frame. When the camera is far from the data
// (more than 4 diagonals of its bounds), the ray is clipped to the bounds and re-based to start
// where it enters them, so float32 from there on loses nothing; near the data the float ray is
// already as precise as the float32 sphere positions, and the clip (three divisions per ray) is
// skipped. Shared with the benchmark's raw-Embree baseline, so both trace the very same rays.
#pragma once

#include <cstdint>

#include "math/Bounds3.h"
#include "render/Camera.h"
#include "trace/SphereBvh.h"

namespace vicinity {

class PrimaryRays {
 public:
  PrimaryRays(const Camera& camera, const SphereBvh& bvh, int factor, int sample_width, std::uint64_t seed);

  // Image position of sample (sx, sy) in pixels.
  void position(int sx, int sy, double& px, double& py) const;
  // False when there is nothing to trace (an empty BVH, or a far camera's ray that misses the
  // bounds). Otherwise `origin` is where the traced ray starts (local frame), `direction` unit
  // length, `start` the distance from the camera to `origin` (0 unless re-based).
  bool ray(int sx, int sy, Vec3d& origin, Vec3d& direction, double& start) const;
  // Every ray starts outside every sphere: re-based rays start outside the bounds, and a pinhole
  // camera's at its eye, outside them all or not. Decides whether a render may trace the BVH's
  // surface scene (trace/SphereBvh.h), so it is worked out only where there is one.
  bool start_outside_spheres() const { return start_outside_; }

 private:
  const Camera& camera_;
  Vec3d shift_;
  Bounds3d box_;
  bool empty_;
  bool rebase_;  // the camera is far from the data
  bool start_outside_ = false;
  int factor_, sample_width_;
  std::uint64_t seed_;
};

}  // namespace vicinity
