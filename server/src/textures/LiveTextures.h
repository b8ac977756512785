// LiveTextures: the vicinity shading of a live bake (live/LiveBake.h) while it runs, read by
// renders on other threads. Per particle (BVH primitive) a level: none, estimate (a coarse
// E x E texture) or full (res x res, the bake's own texels), each 8 bits per texel.
//
// Race-free without locks: a level's texels are written once, by the one thread that bakes
// that particle, and then published by a release store of the particle's level; a render reads
// the level with an acquire load and then only texels that store published. A particle's
// estimate slot is never written again once it is published, nor its full slot.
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
  enum class Level : std::uint8_t { none = 0, estimate = 1, full = 2 };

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

  Level level(std::uint32_t prim) const { return static_cast<Level>(levels_[prim].load(std::memory_order_acquire)); }

  // What one frame reads: the gain and the value of particles without a texture, fixed when
  // the frame starts so that every pixel of it agrees.
  class Sampler {
   public:
    // The ambient factor in [0, 1] of particle `prim` at (u, v). Any thread; no allocation.
    float lookup(std::uint32_t prim, float u, float v) const;

   private:
    friend class LiveTextures;
    const LiveTextures* textures_ = nullptr;
    float gain_ = 0.f;     // from 8-bit units to the ambient factor
    float unknown_ = 1.f;  // the factor of a particle with no texture yet
  };
  Sampler sampler() const;

 private:
  void note_published(std::span<const float> ao);

  std::size_t particles_;
  int resolution_, estimate_resolution_;
  float inv_gamma_, inv_bound_;
  std::unique_ptr<std::atomic<std::uint8_t>[]> levels_;
  std::unique_ptr<std::uint8_t[]> full_, estimates_;  // default-initialised: untouched until written
  std::atomic<std::uint32_t> max_bits_{0};            // the largest value published (float bits; values >= 0)
  std::atomic<std::uint64_t> mean_sum_{0}, mean_count_{0};  // of published textures' mean 8-bit value
};

}  // namespace vicinity
