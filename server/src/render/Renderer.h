// Renderer: ray traces a SphereBvh into a Frame.
//
// Two passes over 16x16-sample tiles in parallel (TBB, the caller's arena; render/TileDealer.h
// deals the tiles, so a long frame shares its workers with other waiting renders):
//   1. trace: primary rays (render/PrimaryRays.h) in packets of 16 (4x4 samples) into a G-buffer
//      of (t, primitive, normal). For a far camera each ray is clipped to the BVH's bounds in
//      double precision and re-based to start where it enters them, so distance costs no float
//      precision and rays that miss the bounds are never traced. Embree finds the sphere; the hit
//      distance and normal are recomputed with the robust double-precision test
//      (trace/SphereIntersect.h). Where the BVH has a surface scene (spheres buried in others
//      left out) and every ray starts outside every sphere, both passes trace that instead.
//   2. shade: colour from the attribute's colour map, Lambert plus optional Phong from one
//      directional light, optional hard shadows (packets of 16 occlusion rays), the ambient
//      term, then the k x k samples of a pixel are averaged and encoded to sRGB.
// Edges run on the G-buffer's depth at sample resolution and are filtered down to pixels.
//
// Every random number derives from (settings.seed, sample index) and every pixel is computed
// independently, so the image is the same bit for bit for any number of threads. The Renderer
// keeps its G-buffer between frames (no allocation per frame at a steady size), and a frame that
// only shades differently (textures that improved, a colour map, the light) reuses it instead of
// tracing again: the render() that takes the BVH's shared_ptr. It keeps the shadow rays' answers
// too (one byte a sample, while shadows are on), so such a frame under the same light traces no
// shadow ray either: a live-AO refresh of a resting view with shadows costs only its lookups.
#pragma once

#include <tbb/enumerable_thread_specific.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "render/Camera.h"
#include "render/Frame.h"
#include "render/RenderSettings.h"
#include "render/RenderStop.h"
#include "trace/SphereBvh.h"

namespace vicinity {

// The unit direction towards the light: the settings' own, or from the camera's upper left.
// Throws InputError for a zero or non-finite direction.
Vec3d light_direction(const ShadingSettings& shading, const Camera& camera);

class Renderer {
 public:
  // Throws InputError for settings that make no image (size, supersampling, reduce, unknown
  // attribute), and RenderStopped when `stop` asks for it (checked per tile; the depth buffer of
  // a stopped frame is dropped, so edges() then marks nothing).
  Frame render(const SphereBvh& bvh, const CameraParams& camera, const RenderSettings& settings, const RenderStop& stop = {});

  // The same frame, bit for bit, but when the last frame traced this same BVH (the same object,
  // still alive) from the same camera, sample grid and seed to the end, its G-buffer is shaded
  // again and no primary ray is traced (Frame::primary_rays 0, timings.trace_ms 0); when that
  // last frame also traced shadow rays along the same light, none is traced again
  // (Frame::shadow_rays 0). A session's frames after its live AO improved, or after a shading
  // change, cost only their shading.
  Frame render(const std::shared_ptr<const SphereBvh>& bvh, const CameraParams& camera, const RenderSettings& settings,
               const RenderStop& stop = {});

  // The edge overlay for a new threshold from the last frame's cached depth: traces no ray.
  std::vector<std::uint8_t> edges(const EdgeSettings& edges) const;

 private:
  struct Sample {
    float t;
    std::uint32_t primitive;
    float nx, ny, nz;  // unit normal facing the viewer, scene frame
    bool inside;       // the camera is inside this sphere: no shadow ray
  };

  // What a G-buffer was traced from: a frame with the same key needs no trace.
  struct TraceKey {
    std::weak_ptr<const SphereBvh> bvh;  // identity without ownership: a new BVH never matches an expired one
    CameraParams camera;
    int sample_width = 0, sample_height = 0, factor = 0;
    std::uint64_t seed = 0;
    bool complete = false;  // the trace ran to its end (a stopped one leaves the G-buffer half done)
  };

  Frame render_frame(const SphereBvh& bvh, const CameraParams& camera, const RenderSettings& settings, const RenderStop& stop,
                     const std::shared_ptr<const SphereBvh>* shared);
  void trace(const SphereBvh& bvh, const Camera& camera, const RenderStop& stop);
  void shade(const SphereBvh& bvh, const Camera& camera, const RenderSettings& settings, const RenderStop& stop, Frame& frame);
  void throw_if_stopped(const RenderStop& stop);

  int sample_width_ = 0, sample_height_ = 0, factor_ = 1, pixel_width_ = 0, pixel_height_ = 0;
  std::uint64_t seed_ = 0;
  double mean_radius_ = 1;
  TraceKey traced_key_;
  TracedScene traced_{};  // this frame's: the BVH's surface scene where rays start outside every sphere
  std::vector<Sample> gbuffer_;
  std::vector<float> sample_depth_;
  std::vector<std::uint8_t> lit_;   // per G-buffer sample: 1 unless a shadow ray was blocked
  std::optional<Vec3f> lit_light_;  // the light lit_ answers for this G-buffer; none: not valid
  tbb::enumerable_thread_specific<std::vector<TexelDemand>> live_demand_;  // per thread, kept warm between frames
};

}  // namespace vicinity
