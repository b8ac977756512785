// Linear [0, 1] -> 8-bit sRGB through a table: the exact transfer function costs a pow() per
// channel, which at 1280x720 is tens of milliseconds. 8192 entries keep the result within one
// step of the exact rounding everywhere (the steepest part of the curve, near black, has slope
// 12.92: 12.92 * 255 / 8191 = 0.4 of a step).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "render/ColorMap.h"

namespace vicinity {

class Srgb8Encoder {
 public:
  static constexpr int kEntries = 8192;
  Srgb8Encoder() {
    for (int i = 0; i < kEntries; ++i)
      table_[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(
          std::lround(255.f * linear_to_srgb(static_cast<float>(i) / (kEntries - 1))));
  }
  std::uint8_t encode(float linear) const {
    const float clamped = linear > 0.f ? (linear < 1.f ? linear : 1.f) : 0.f;  // NaN -> 0
    return table_[static_cast<std::size_t>(clamped * (kEntries - 1) + 0.5f)];
  }

 private:
  std::array<std::uint8_t, kEntries> table_{};
};

}  // namespace vicinity
