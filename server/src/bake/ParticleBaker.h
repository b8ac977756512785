// ParticleBaker: the vicinity shading of one particle at a time. Finds its inside texels (exact
// test on the sphere grid, or the 2004 back-face test), runs the hidden-particle probe, samples
// every outside texel (TexelSampler) and dilates the inside texels. Also the live bake's cheap
// first estimate: a coarse texture from a few rays per texel. One object per thread.
//
// Every random number derives from (seed, the particle's source id), so a particle's rows do not
// depend on the thread, the order or the crop it is baked in. A texel's rays sit at a known
// offset in that stream, so bake_texels() gives any subset of the texels exactly as bake() does.
#pragma once

#include <cstdint>
#include <span>

#include "bake/BakeSettings.h"
#include "bake/Dilation.h"
#include "bake/StopSignal.h"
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

  // The live bake's pass over the texels a view reads. Bakes the outside texels of `prim` that
  // `wanted` names (texel_mask bits) into rows.ao, each the value bake() gives it bit for bit,
  // leaving the other outside texels of rows.ao as they are; sets rows.inside and zeroes
  // rows.ao at every inside texel. `visible`: in, whether the hidden-particle probe already let
  // a ray escape (the probe is skipped); out, whether it has now (it stops at the first escape,
  // wanted texels first). Returns:
  //   texels: the wanted texels are baked (bake_rest() adds the others later);
  //   whole:  rows hold bake()'s rows for the whole particle: a wanted texel is inside another
  //           sphere (its dilated value needs every texel), the settings draw texels unevenly
  //           (adaptive sampling, the back-face test, baked light), or the probe found it hidden.
  enum class Texels : std::uint8_t { texels, whole };
  Texels bake_texels(std::uint32_t prim, std::span<const std::uint64_t> wanted, bool& visible, const ParticleRows& rows,
                     std::uint64_t& inside_count);
  // The rest of a particle whose texels `done` names are in rows (from bake_texels(), whose
  // `visible` it takes): bakes every other outside texel and dilates the inside ones, giving
  // bake()'s rows bit for bit.
  void bake_rest(std::uint32_t prim, std::span<const std::uint64_t> done, bool& visible, const ParticleRows& rows,
                 std::uint64_t& inside_count);

  // A coarse estimate of the particle's AO: res x res texels (res divides nothing in particular;
  // the live bake uses 4) of `rays` rays each, on a random stream of its own (so the full bake's
  // rays are the same with or without it), inside texels found by the exact test and dilated.
  // Writes res * res values to `ao`. A particle none of whose rays escapes gets all 0, as the
  // hidden-particle probe would give it.
  void estimate(std::uint32_t prim, int res, int rays, std::span<float> ao);

  const TexelCounters& counters() const { return sampler_.counters(); }

  // The flags that interrupt bake(), bake_texels() and bake_rest() between texels (nullptr:
  // none); `stop` must outlive the calls. Clears interrupted().
  void set_stop(const StopSignal* stop) {
    stop_ = stop;
    interrupted_ = false;
  }
  // Whether the last of those calls stopped part way: its rows are incomplete, use none of them.
  bool interrupted() const { return interrupted_; }

 private:
  // Sets inside[] by the exact test (all 0 without it) and outside_before_; returns the number
  // of outside texels and adds the inside ones to inside_count.
  int mark_inside(std::uint32_t prim, std::uint8_t* inside, std::uint64_t& inside_count);
  // bake_texels() over the mask's texels, or (complement) over the outside texels it leaves out.
  Texels bake_subset(std::uint32_t prim, std::span<const std::uint64_t> mask, bool complement, bool& visible, const ParticleRows& rows,
                     std::uint64_t& inside_count);
  void finish_texels(const ParticleRows& rows);
  // Whether the stop signal is raised now (and so interrupted()).
  bool stop_now() {
    if (stop_ && stop_->raised()) interrupted_ = true;
    return interrupted_;
  }
  // The hidden-particle probe of the particle begun in the sampler: whether any of its rays
  // escapes. That verdict does not depend on the order the rays are traced in, so the texels
  // `first_pass(k)` accepts go first and tracing stops at the first escape (within a packet).
  template <typename FirstPass>
  bool probe_escapes(std::uint64_t id, const std::uint8_t* inside, FirstPass first_pass);

  const SphereBvh& bvh_;
  const SphereGrid& grid_;
  const BakeSettings& settings_;
  int res_;
  TexelSampler sampler_;
  DilationScratch dilation_;
  std::vector<std::uint8_t> estimate_inside_;
  std::vector<std::uint32_t> outside_before_;  // per texel: outside texels before it (its rays' offset)
  const StopSignal* stop_ = nullptr;
  bool interrupted_ = false;
};

}  // namespace vicinity
