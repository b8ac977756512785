// The live-AO benchmarks' view: a scene cut by the plane z = middle (the crop z <= middle, a
// half-space cut) and a camera that looks at the cut face from above and to the side.
#pragma once

#include "render/Camera.h"
#include "scene/Crop.h"
#include "scene/Scene.h"

namespace vicinity::bench {

// z <= middle + raise x the scene's height.
inline Crop lower_half(const Scene& scene, double raise = 0) {
  const Bounds3d b = scene.bounds();
  Crop crop;
  crop.box = Bounds3d{b.lo - Vec3d(1, 1, 1), {b.hi.x + 1, b.hi.y + 1, 0.5 * (b.lo.z + b.hi.z) + raise * (b.hi.z - b.lo.z)}};
  return crop;
}

inline CameraParams looking_at_cut_face(const Scene& scene) {
  const Bounds3d b = scene.bounds();
  const Vec3d centre = 0.5 * (b.lo + b.hi), extent = b.hi - b.lo;
  CameraParams camera;
  camera.look_at = {centre.x, centre.y, 0.5 * (b.lo.z + b.hi.z)};
  camera.eye = camera.look_at + Vec3d(0.6 * extent.x, -0.9 * extent.y, 1.0 * extent.z);
  camera.up = {0, 0, 1};
  return camera;
}

}  // namespace vicinity::bench
