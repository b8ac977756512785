// LiveTextures: the vicinity shading of a live bake (live/LiveBake.h) while it runs, read by
// renders on other threads. Per particle (BVH primitive) a level: none, estimate (a coarse
// E x E texture), partial (res x res, the bake's own value at the texels of a mask, the
// estimate's elsewhere) or full (res x res, the bake's own texels), each 8 bits per texel.
//
// Race-free without locks: a particle is baked by one thread at a time. An estimate is
// written once and published by a release store of the level; a render reads the level with
// an acquire load and then only texels that store published. The res x res slot is written at
// the first partial publish (then level partial), again texel by texel as more of it becomes
// exact (atomic byte stores, each texel's mask bit set after it with release), and once more at
// full; renders read a partial slot with atomic byte loads and a full one (never written again)
// plainly. A texel of the mask holds its final value, so a lookup whose four texels are all in
// the mask (or full) is exact: what the converged bake shows there.
//
// Values: texels hold (ao / bound)^(1 / gamma) in 8 bits, `bound` being the largest luminance
// the background can give (so no texel saturates); the sampler multiplies by the gain that maps
// the brightest value baked so far to 1, as TextureSet's quantisation by its maximum does, so a
// live frame brightens like the finished one. Particles with no estimate yet show the mean of
// those that have one. Memory is allocated once (bytes_for()); pages of slots never written are
// never touched.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

namespace vicinity {

class LiveTextures {
 public:
  enum class Level : std::uint8_t { none = 0, estimate = 1, partial = 2, full = 3 };
  // What a lookup reports for its texels when every one is exact.
  static constexpr std::uint32_t kExact = ~0u;

  LiveTextures(std::size_t particles, int resolution, int estimate_resolution, float gamma, float bound);
  static std::size_t bytes_for(std::size_t particles, int resolution, int estimate_resolution);

  std::size_t size() const { return particles_; }
  int resolution() const { return resolution_; }
  int estimate_resolution() const { return estimate_resolution_; }
  std::size_t memory_bytes() const { return bytes_for(particles_, resolution_, estimate_resolution_); }

  // Bake threads, once per particle and level: linear AO values, estimate_resolution^2 or
  // resolution^2 of them. A full texture replaces the estimate for good.
  void publish_estimate(std::uint32_t prim, std::span<const float> ao);
  void publish_full(std::uint32_t prim, std::span<const float> ao);
  // The bake's final values of the texels `texels` names (texel_mask bits; resolution^2 values in
  // `ao`, only those read). No effect on a full particle.
  void publish_partial(std::uint32_t prim, std::span<const float> ao, std::span<const std::uint64_t> texels);
  // A stand-in of resolution^2 values (another crop's texture: live/Reuse.h's approximate_reuse)
  // for a particle with nothing yet: level partial with no exact texel, so renders show it and
  // the bake still bakes every texel. Its values count towards the gain as baked ones do (a
  // crop's brightest texel is an open one's, about the same in any crop), so stand-ins shown
  // before anything is baked are not black; not towards the value of particles with nothing
  // (stand-ins are the particles far from a cut, many of them buried: their mean is darker
  // than what the cut exposed).
  void publish_provisional(std::uint32_t prim, std::span<const float> ao);

  Level level(std::uint32_t prim) const { return static_cast<Level>(levels_[prim].load(std::memory_order_acquire)); }
  // The texels of a partial particle that hold their final value (texel_mask words); the bake
  // thread that publishes it, or a reader after level() said partial.
  std::span<const std::uint64_t> exact_texels(std::uint32_t prim) const { return {masks_.get() + prim * mask_words_, mask_words_}; }

  // What one frame reads: the gain and the value of particles without a texture, fixed when
  // the frame starts so that every pixel of it agrees.
  class Sampler {
   public:
    // The ambient factor in [0, 1] of particle `prim` at (u, v). Any thread; no allocation.
    // With `missing`: kExact when the four texels read hold their final values, otherwise the
    // footprint (bilinear::footprint_base at the full resolution) the bake must still do.
    float lookup(std::uint32_t prim, float u, float v, std::uint32_t* missing = nullptr) const;

   private:
    friend class LiveTextures;
    const LiveTextures* textures_ = nullptr;
    float gain_ = 0.f;     // from 8-bit units to the ambient factor
    float unknown_ = 1.f;  // the factor of a particle with no texture yet
  };
  Sampler sampler() const;

 private:
  void note_published(std::span<const float> ao);
  void note_published(std::span<const float> ao, std::span<const std::uint64_t> texels);
  std::uint8_t encode(float ao) const;

  std::size_t particles_;
  int resolution_, estimate_resolution_;
  float inv_gamma_, inv_bound_;
  std::unique_ptr<std::atomic<std::uint8_t>[]> levels_;
  std::size_t mask_words_;
  std::unique_ptr<std::uint8_t[]> full_, estimates_;  // default-initialised: untouched until written
  std::unique_ptr<std::uint64_t[]> masks_;            // per particle: its exact texels while partial
  std::atomic<std::uint32_t> max_bits_{0};            // the largest value published (float bits; values >= 0)
  std::atomic<std::uint64_t> mean_sum_{0}, mean_count_{0};  // of published textures' mean 8-bit value
};

}  // namespace vicinity
