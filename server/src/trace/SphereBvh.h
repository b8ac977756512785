// SphereBvh: an Embree BVH over a CropSelection of a Scene's particles (RAII for the Embree
// scene), plus what queries need next to it: the float4 (x, y, z, r) buffer in the scene's local
// frame, the map from Embree primitive to particle index, the selection's bounds and mean radius.
// Built once per crop; immutable and safe to query from any number of threads afterwards.
//
// Optionally also a second, smaller Embree scene of the surface: the spheres minus those whose
// whole surface lies inside the others (trace/HiddenSpheres.h), which rays from outside every
// sphere never see first. Renders trace it when their rays start outside every sphere; bakes and
// everything else use the whole scene, as do renders from a camera inside a sphere.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "math/Bounds3.h"
#include "scene/Crop.h"
#include "scene/OverlapCheck.h"
#include "scene/Scene.h"
#include "trace/EmbreeDevice.h"

namespace vicinity {

struct SphereBvhStats {
  double build_ms = 0;
  std::int64_t bvh_bytes = 0;     // what Embree allocated for this BVH (and its surface scene)
  std::size_t buffer_bytes = 0;   // our sphere buffers and primitive maps
  std::size_t hidden = 0;         // spheres left out of the surface scene
};

// Whether to build the surface scene: worth it only where many spheres are buried in others
// (the radius warning's scenes, scene/OverlapCheck.h); elsewhere the test costs and finds few.
enum class HiddenSurfaces { kKeep, kLeaveOut };
inline HiddenSurfaces hidden_surfaces_for(const OverlapEstimate& overlaps) {
  return overlaps.radius_looks_wrong() ? HiddenSurfaces::kLeaveOut : HiddenSurfaces::kKeep;
}

// What a render traces: an Embree scene and the map from its primitive ids to the BVH's.
struct TracedScene {
  RTCScene handle;
  const std::uint32_t* primitives;  // null: the ids are the BVH's own
  std::uint32_t primitive(std::uint32_t id) const { return primitives ? primitives[id] : id; }
};

class SphereBvh {
 public:
  // Builds on the calling thread's TBB arena (so callers choose the thread count).
  SphereBvh(EmbreeDevice& device, const Scene& scene, CropSelection selection,
            HiddenSurfaces hidden = HiddenSurfaces::kKeep);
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
  // The scene a render traces: the surface scene when there is one and every ray starts outside
  // every sphere, else the whole one.
  TracedScene traced(bool rays_start_outside) const {
    if (surface_ && rays_start_outside) return {surface_.get(), surface_primitives_.data()};
    return {scene_.get(), nullptr};
  }
  bool has_surface_scene() const { return surface_ != nullptr; }
  // True when `point` (local frame) lies inside a sphere (closed). Linear in the spheres: asked
  // once a frame, only where there is a surface scene.
  bool inside_any(const Vec3f& point) const;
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
  using OwnedScene = std::unique_ptr<RTCSceneTy, SceneRelease>;
  // Owned from rtcNewScene on, so a check() that throws in the constructor releases it.
  OwnedScene scene_;
  OwnedScene surface_;                          // null unless built and some sphere is hidden
  std::vector<float> surface_spheres_;          // x, y, z, r of the surface scene's spheres, padded
  std::vector<std::uint32_t> surface_primitives_;  // its primitive ids -> ours
  OwnedScene build_scene(EmbreeDevice& device, const std::vector<float>& spheres, std::size_t n, const char* what);
  void build_surface(EmbreeDevice& device);
  SphereBvhStats stats_;
};

}  // namespace vicinity
