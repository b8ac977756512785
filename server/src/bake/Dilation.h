// Fills a particle's inside texels from their outside neighbours (wrapping in u, clamped in v),
// ring by ring, until every texel has a value; a texture with no outside texel at all (a buried
// particle) becomes 0.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace vicinity {

// Per-thread buffers, reused from particle to particle (the bake's loop allocates nothing).
struct DilationScratch {
  std::vector<float> next;
  std::vector<std::uint8_t> filled, next_filled;
};

void dilate_inside(int res, std::span<float> ao, std::span<const std::uint8_t> inside, DilationScratch& scratch);

}  // namespace vicinity
