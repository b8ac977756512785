// Rng: PCG32 (O'Neill 2014), the generator pbrt-v4 uses. Small (16 bytes), fast, and seekable by
// stream: Rng(seed, stream) gives independent sequences, which is how per-particle streams are
// derived from (seed, particle id) so results never depend on thread count or chunking.
#pragma once

#include <cstdint>

namespace vicinity {

class Rng {
 public:
  explicit constexpr Rng(std::uint64_t seed = 0x853c49e6748fea9bULL, std::uint64_t stream = 0xda3e39cb94b95bdbULL) {
    set_sequence(seed, stream);
  }

  constexpr void set_sequence(std::uint64_t seed, std::uint64_t stream) {
    state_ = 0;
    inc_ = (stream << 1u) | 1u;
    next_u32();
    state_ += seed;
    next_u32();
  }

  constexpr std::uint32_t next_u32() {
    const std::uint64_t old = state_;
    state_ = old * 0x5851f42d4c957f2dULL + inc_;
    const auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
    const auto rot = static_cast<std::uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((~rot + 1u) & 31u));
  }

  // Skips the next `delta` numbers in O(log delta) (Brown's jump-ahead for LCGs, as pbrt-v4's
  // RNG::Advance): the live bake draws a texel's rays without drawing the texels before it.
  constexpr void advance(std::uint64_t delta) {
    std::uint64_t multiplier = 0x5851f42d4c957f2dULL, increment = inc_;
    std::uint64_t total_multiplier = 1, total_increment = 0;
    while (delta > 0) {
      if (delta & 1u) {
        total_multiplier *= multiplier;
        total_increment = total_increment * multiplier + increment;
      }
      increment = (multiplier + 1) * increment;
      multiplier *= multiplier;
      delta >>= 1u;
    }
    state_ = total_multiplier * state_ + total_increment;
  }

  friend constexpr bool operator==(const Rng&, const Rng&) = default;

  // Uniform in [0, 1): 24 random bits, so the result is exactly representable and never 1.
  constexpr float uniform_float() { return static_cast<float>(next_u32() >> 8) * 0x1p-24f; }
  // Uniform in [0, 1) with 53 random bits.
  constexpr double uniform_double() {
    const std::uint64_t hi = next_u32(), lo = next_u32();
    return static_cast<double>(((hi << 32) | lo) >> 11) * 0x1p-53;
  }
  // Uniform integer in [0, bound), unbiased (Lemire's rejection is overkill here; modulo bias for
  // bound << 2^32 is below 1e-5 and these draws only place generated particles).
  constexpr std::uint32_t uniform_below(std::uint32_t bound) { return static_cast<std::uint32_t>(
      (static_cast<std::uint64_t>(next_u32()) * bound) >> 32); }

 private:
  std::uint64_t state_ = 0, inc_ = 0;
};

}  // namespace vicinity
