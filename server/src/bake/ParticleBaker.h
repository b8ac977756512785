// ParticleBaker: the vicinity shading of one particle at a time. Finds its inside texels (exact
// test on the sphere grid, or the 2004 back-face test), runs the hidden-particle probe, samples
// every outside texel (TexelSampler) and dilates the inside texels. Also the live bake's cheap
// first estimate: a coarse texture from a few rays per texel. One object per thread.
//
// Every random number derives from (seed, the particle's source id), so a particle's rows do not
// depend on the thread, the order or the crop it is baked in.
#pragma once

#include <cstdint>
#include <span>

#include "bake/BakeSettings.h"
#include "bake/Dilation.h"
#include "bake/TexelSampler.h"
#include "trace/SphereBvh.h"
#include "trace/SphereGrid.h"

namespace vicinity {

// One particle's rows: res * res values each (texel (i, j) at j * res + i); `light` is empty
// without baked light.
struct ParticleRows {
  std::span<float> ao;
  std::span<std::uint8_t> inside;
  std::span<float> light;
};

class ParticleBaker {
 public:
  ParticleBaker(const SphereBvh& bvh, const SphereGrid& grid, const BakeSettings& settings);

  // Bakes primitive `prim` into `rows`. Returns false when the particle was left out as hidden
  // (every texel 0). Adds the particle's inside texels to `inside_count`.
  bool bake(std::uint32_t prim, const ParticleRows& rows, std::uint64_t& inside_count);

  // A coarse estimate of the particle's AO: res x res texels (res divides nothing in particular;
  // the live bake uses 4) of `rays` rays each, on a random stream of its own (so the full bake's
  // rays are the same with or without it), inside texels found by the exact test and dilated.
  // Writes res * res values to `ao`. A particle none of whose rays escapes gets all 0, as the
  // hidden-particle probe would give it.
  void estimate(std::uint32_t prim, int res, int rays, std::span<float> ao);

  const TexelCounters& counters() const { return sampler_.counters(); }

 private:
  const SphereBvh& bvh_;
  const SphereGrid& grid_;
  const BakeSettings& settings_;
  int res_;
  TexelSampler sampler_;
  DilationScratch dilation_;
  std::vector<std::uint8_t> estimate_inside_;
};

}  // namespace vicinity
