// TexelSampler: the rays of one texel. For the particle set by begin_particle() it draws a
// texel's rays (TexelRays), lets the particle's near neighbours answer the rays they stop
// (NearNeighbours) and traces the rest with Embree in packets of 16, which may mix the texels of
// one particle, summing what escapes per texel. Also the baked direct light from the same
// sample origins, and the 2004 method's back-face inside test. One object per thread; nothing
// here allocates after construction.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <vector>

#include "bake/BakeSettings.h"
#include "bake/NeighbourCulling.h"
#include "bake/TexelRays.h"
#include "math/Rng.h"
#include "trace/RayPacket.h"
#include "trace/SphereBvh.h"
#include "trace/SphereGrid.h"

namespace vicinity {

// Up to 16 occlusion rays for rtcOccluded16, each remembering its texel, the value it adds if
// it escapes, and whether the neighbour test already said blocked (verify mode traces those too).
struct OcclusionPacket {
  static constexpr int kLanes = 16;
  // Value-initialised: Debian's Embree (built with assertions) aborts on garbage in the unused
  // lanes of a partial packet although they are masked off.
  alignas(64) RTCRay16 rays{};
  int valid[kLanes];
  int texel[kLanes];
  float value[kLanes];
  bool culled[kLanes];
  int lanes = 0;

  // Returns true when the packet is full and must be traced.
  bool add(const Vec3f& origin, const Vec3f& direction, float tfar, int texel_index, float escaped_value, bool culled_here) {
    set_ray(rays, lanes, origin, direction, tfar);
    valid[lanes] = -1;
    texel[lanes] = texel_index;
    value[lanes] = escaped_value;
    culled[lanes] = culled_here;
    return ++lanes == kLanes;
  }

  // Traces the lanes and calls escaped(texel, value) for each ray that escapes and was not culled;
  // returns how many culled rays escaped (disagreements of the neighbour test with Embree).
  template <typename Escaped>
  std::uint64_t trace(RTCScene scene, RTCIntersectContext* context, Escaped escaped) {
    if (lanes == 0) return 0;
    for (int l = lanes; l < kLanes; ++l) valid[l] = 0;
    rtcOccluded16(valid, scene, context, &rays);
    std::uint64_t disagreements = 0;
    for (int l = 0; l < lanes; ++l) {
      const bool free = rays.tfar[l] >= 0.f;
      if (culled[l]) disagreements += free;
      else if (free) escaped(texel[l], value[l]);
    }
    lanes = 0;
    return disagreements;
  }
};

// Rays traced and answered, per thread; the schedulers add them to a BakeProgress.
struct TexelCounters {
  std::uint64_t rays = 0, culled = 0, disagreements = 0;
  std::uint64_t escaped = 0;  // the hidden-particle probe asks whether any escaped
  std::uint64_t light_rays = 0, light_culled = 0;
};

class TexelSampler {
 public:
  TexelSampler(const SphereBvh& bvh, const SphereGrid& grid, const BakeSettings& settings);

  // The particle whose texels follow: its sphere, ray length and near neighbours; clears the sums
  // and drops the rays an interrupted particle left in the packets.
  void begin_particle(std::uint32_t prim);
  // Zeroes the per-texel sums (between the hidden-particle probe and the bake proper).
  void clear_sums();

  // Traces `count` rays of texel (i, j) of a res x res texture from `rng`; escaping rays add to
  // the sum of texel slot j * res + i. Adaptive sampling (settings, and only for the full
  // `samples` at the bake's resolution) resolves `adaptive_min` rays, then batches of 16 until
  // the standard error of the mean is below the tolerance. With `light`, also bakes the texel's
  // direct light from the same origins. Other resolutions than the bake's (the live bake's
  // estimates) test every ray against all near neighbours.
  void sample(int i, int j, int res, int count, Rng& rng, bool light = false);
  // The 2004 inside test: traces the texel's rays to their closest hit, sums the escaping ones
  // and returns whether at least back_face_fraction of them hit a back face.
  bool sample_back_faces(int i, int j, int count, Rng& rng);
  // Traces what the packets still hold (call before reading sums).
  void flush();
  void flush_light();

  // The texel's mean visibility: its sum over the rays it traced.
  float mean(int texel) const {
    return sums_[static_cast<std::size_t>(texel)] / static_cast<float>(counts_[static_cast<std::size_t>(texel)]);
  }
  float light_sum(int texel) const { return light_sums_[static_cast<std::size_t>(texel)]; }
  const TexelCounters& counters() const { return counters_; }

 private:
  struct Cone {
    Vec3f axis;
    float cos_half_angle, sin_half_angle;
  };
  void gather_neighbours();  // once per particle, before the first texel that uses them
  void resolve(int first, int last, int texel);
  void sample_light(int texel, bool selected);

  const SphereBvh& bvh_;
  const SphereGrid& grid_;
  const BakeSettings& settings_;
  Background background_;
  int res_, samples_;
  float tfar_;
  std::vector<float> sums_, squares_;  // per texel: sum and sum of squares of the ray contributions
  std::vector<int> counts_;            // per texel: rays traced (fewer than `samples` when adaptive)
  TexelRays texel_rays_;
  std::vector<std::int32_t> blocked_;  // per ray of the texel: stopped by a near neighbour
  NearNeighbours neighbours_;
  std::uint32_t prim_ = 0;             // the particle of begin_particle()
  bool neighbours_pending_ = false;    // its neighbours are not gathered yet
  std::vector<Cone> texel_cones_;      // per texel: the cone of its normals (the same for every particle)
  RTCIntersectContext context_;
  OcclusionPacket packet_;             // AO rays: value = the background's luminance
  TexelCounters counters_;

  // Baked direct light: the texel's sample origins that face the light, all with direction l,
  // as a TexelRays batch so NearNeighbours::mark_blocked tests them like the AO rays; its own
  // packet, so the AO packets (and sums) are exactly those of a bake without light.
  bool with_light_ = false;
  Vec3f light_direction_{0, 0, 1};
  TexelRays light_batch_;
  std::vector<float> light_weight_;    // per batch ray: n.l > 0
  std::vector<std::int32_t> light_blocked_;
  std::vector<float> light_sums_;      // per texel: sum of n.l over the samples that see the light
  OcclusionPacket light_packet_;       // value = n.l
};

}  // namespace vicinity
