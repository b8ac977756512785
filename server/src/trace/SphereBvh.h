// SphereBvh: an Embree BVH over a CropSelection of a Scene's particles (RAII for the Embree
// scene), plus what queries need next to it: the float4 (x, y, z, r) buffer in the scene's local
// frame, the map from Embree primitive to particle index, the selection's bounds and mean radius.
// Built once per crop; immutable and safe to query from any number of threads afterwards.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "math/Bounds3.h"
#include "scene/Crop.h"
#include "scene/Scene.h"
#include "trace/EmbreeDevice.h"

namespace vicinity {

struct SphereBvhStats {
  double build_ms = 0;
  std::int64_t bvh_bytes = 0;     // what Embree allocated for this BVH
  std::size_t buffer_bytes = 0;   // our sphere buffer and primitive map
};

class SphereBvh {
 public:
  // Builds on the calling thread's TBB arena (so callers choose the thread count).
  SphereBvh(EmbreeDevice& device, const Scene& scene, CropSelection selection);
  SphereBvh(const SphereBvh&) = delete;
  SphereBvh& operator=(const SphereBvh&) = delete;

  RTCScene handle() const { return scene_.get(); }
  const Scene& scene() const { return *source_; }
  std::size_t size() const { return selection_.size(); }
  std::uint32_t particle(std::uint32_t primitive) const { return selection_[primitive]; }
  Vec3f centre(std::uint32_t primitive) const {
    const float* s = &spheres_[4 * static_cast<std::size_t>(primitive)];
    return {s[0], s[1], s[2]};
  }
  float radius(std::uint32_t primitive) const { return spheres_[4 * static_cast<std::size_t>(primitive) + 3]; }
  const Bounds3f& local_bounds() const { return bounds_; }  // of the selected spheres, scene frame
  double mean_radius() const { return mean_radius_; }
  const SphereBvhStats& stats() const { return stats_; }

 private:
  const Scene* source_;
  CropSelection selection_;
  std::vector<float> spheres_;  // x, y, z, r per primitive, plus one float4 of padding
  Bounds3f bounds_;
  double mean_radius_ = 0;
  struct SceneRelease {
    void operator()(RTCScene scene) const { rtcReleaseScene(scene); }
  };
  // Owned from rtcNewScene on, so a check() that throws in the constructor releases it.
  std::unique_ptr<RTCSceneTy, SceneRelease> scene_;
  SphereBvhStats stats_;
};

}  // namespace vicinity
