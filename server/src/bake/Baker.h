// bake(): vicinity shading for every particle of a SphereBvh (a crop of a scene).
//
// Per particle, a res x res texture over its sphere (textures/UvMapping.h). A texel whose centre
// lies inside another particle is an *inside* texel: it traces no ray, and after the particle's
// texels are baked it takes the average of its outside neighbours (wrapping in u, clamped in v),
// repeated until all are filled, so bilinear lookups do not bleed dark along intersection circles.
// Every other texel shoots `samples` rays: origins jittered over the texel's (u, v) square on the
// sphere, offset along the normal by 1e-3 radius, directions cosine-distributed over the normal's
// hemisphere from a second, independently permuted jittered pattern; an escaping ray adds the
// background's luminance in its direction, a blocked one nothing; the texel is the mean.
//
// With settings.light, every outside texel also gets a direct-light value: the mean over the same
// S sample points of intensity * max(0, n.l) * visible, `visible` being one unbounded shadow ray
// towards l (no random numbers: the AO is bit-identical with and without it). Samples facing
// away from l trace nothing. Inside texels are dilated as for AO; hidden particles get 0.
//
// Particles are baked in parallel (bake/BakeScheduler.h: TBB, the caller's arena, one
// ParticleBaker per thread) in chunks; each chunk's rows are handed to `sink` in particle order,
// so a million-particle bake never holds all its texels.
// Every random number derives from (seed, the particle's source id), so the result does not
// depend on threads, chunking or crop.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>

#include "bake/BakeProgress.h"
#include "bake/BakeSettings.h"
#include "trace/SphereBvh.h"

namespace vicinity {

struct BakeResult {
  std::uint64_t rays = 0, inside_texels = 0, culled_rays = 0, culling_disagreements = 0, hidden_particles = 0;
  std::uint64_t light_rays = 0, light_culled_rays = 0;  // baked light's shadow rays (0 without light)
  float ao_max = 0.f;
  float light_max = 0.f;  // the largest baked light value (0 without light)
  bool cancelled = false;
};

// Rows handed to the sink: `count` particles from `first`, res*res linear AO values each, the
// inside flags in the same layout, and the baked direct light in the same layout (empty when
// settings.light is not set).
using BakeSink = std::function<void(std::uint64_t first, std::size_t count, std::span<const float> ao,
                                    std::span<const std::uint8_t> inside, std::span<const float> light)>;

// Throws InputError for invalid settings.
BakeResult bake(const SphereBvh& bvh, const BakeSettings& settings, BakeProgress& progress, const BakeSink& sink);

// Bakes chosen ranges of a SphereBvh's particles, any number of times and in any order, with the
// state a bake needs (the sphere grid of the inside test, the per-thread bakers) built once.
// bake() above is a loop over it; the distributed bake (distributed/) hands each rank's chunks to
// one. A particle's rows are the same whichever range, order or thread bakes it.
class ChunkBaker {
 public:
  // Throws InputError for invalid settings. `bvh` and `settings` must outlive the baker.
  ChunkBaker(const SphereBvh& bvh, const BakeSettings& settings);
  ~ChunkBaker();
  ChunkBaker(const ChunkBaker&) = delete;
  ChunkBaker& operator=(const ChunkBaker&) = delete;

  // Bakes primitives [first, first + count) of the BVH (rows of the file) in parallel on the
  // calling thread's TBB arena, adds to `progress`, then hands all `count` rows to `sink` in one
  // call. Returns false, without calling the sink, when progress.cancel was set.
  bool bake(std::uint64_t first, std::size_t count, BakeProgress& progress, const BakeSink& sink);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace vicinity
