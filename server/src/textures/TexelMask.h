// TexelMask: a set of a res x res texture's texels as bits (texel k = j * res + i is bit k % 64
// of word k / 64), for the live bake's texels that a view reads and the texels a particle has
// exactly. A view of words the owner keeps (per particle, many of them in one array), so a set
// costs res^2 / 8 bytes and no allocation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace vicinity::texel_mask {

constexpr std::size_t words(int res) { return (static_cast<std::size_t>(res) * static_cast<std::size_t>(res) + 63) / 64; }
inline bool test(std::span<const std::uint64_t> mask, int texel) {
  return (mask[static_cast<std::size_t>(texel) / 64] >> (static_cast<unsigned>(texel) % 64)) & 1u;
}
inline void set(std::span<std::uint64_t> mask, int texel) {
  mask[static_cast<std::size_t>(texel) / 64] |= std::uint64_t{1} << (static_cast<unsigned>(texel) % 64);
}

}  // namespace vicinity::texel_mask
