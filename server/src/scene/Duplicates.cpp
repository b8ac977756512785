#include "scene/Duplicates.h"

#include <algorithm>
#include <bit>

namespace vicinity {

namespace {

std::uint64_t bits_of(float v) { return std::bit_cast<std::uint32_t>(v); }

// Two passes over the particles before any exact comparison, so the common case (no duplicate)
// touches little memory and never the positions of another particle:
//   1. each particle's hash sets a bit in `seen`, or, when that bit is set already, in `twice`;
//   2. the particles whose bit is in `twice` are the candidates: every duplicate, the first of
//      its group, and about 12% of the rest (bits shared by chance, 8 bits per particle);
// then an exact hash table over the candidates alone. 2 bits per particle, plus the candidates.
class BitSet {
 public:
  explicit BitSet(std::size_t bits) : words_((bits + 63) / 64, 0) {}
  bool test(std::size_t bit) const { return words_[bit >> 6] >> (bit & 63) & 1; }
  void set(std::size_t bit) { words_[bit >> 6] |= std::uint64_t{1} << (bit & 63); }
  void prefetch(std::size_t bit) const { __builtin_prefetch(&words_[bit >> 6]); }

 private:
  std::vector<std::uint64_t> words_;
};

}  // namespace

std::vector<std::uint32_t> find_duplicates(std::span<const float> x, std::span<const float> y, std::span<const float> z,
                                           std::span<const float> radii) {
  std::vector<std::uint32_t> duplicates;
  const std::size_t n = x.size();
  if (n < 2) return duplicates;
  // A multiply per word and one mix: lattice coordinates, whose low mantissa bits are often
  // zero, spread as well as random ones (the top bits are used).
  const auto hash_of = [&](std::size_t i) {
    std::uint64_t h = bits_of(x[i]) * 0x9E3779B97F4A7C15ull ^ bits_of(y[i]) * 0xC2B2AE3D27D4EB4Full ^
                      bits_of(z[i]) * 0x165667B19E3779F9ull ^ (radii.empty() ? 0 : bits_of(radii[i]) * 0x27D4EB2F165667C5ull);
    h ^= h >> 29;
    h *= 0xBF58476D1CE4E5B9ull;
    return h ^ (h >> 32);
  };
  const auto same = [&](std::size_t a, std::size_t b) {
    return bits_of(x[a]) == bits_of(x[b]) && bits_of(y[a]) == bits_of(y[b]) && bits_of(z[a]) == bits_of(z[b]) &&
           (radii.empty() || bits_of(radii[a]) == bits_of(radii[b]));
  };
  // In blocks whose memory is prefetched first: one cache miss per particle, waited for one at a
  // time, would cost as much as loading the file.
  constexpr std::size_t kBlock = 32;
  std::size_t slot_of[kBlock];
  const int filter_shift = 64 - std::bit_width(std::bit_ceil(8 * n) - 1);
  BitSet seen(std::size_t{1} << (64 - filter_shift)), twice(std::size_t{1} << (64 - filter_shift));
  for (std::size_t first = 0; first < n; first += kBlock) {
    const std::size_t count = std::min(kBlock, n - first);
    for (std::size_t k = 0; k < count; ++k) seen.prefetch(slot_of[k] = hash_of(first + k) >> filter_shift);
    for (std::size_t k = 0; k < count; ++k) {
      if (seen.test(slot_of[k])) twice.set(slot_of[k]);
      else seen.set(slot_of[k]);
    }
  }
  std::vector<std::uint32_t> candidates;
  for (std::size_t first = 0; first < n; first += kBlock) {
    const std::size_t count = std::min(kBlock, n - first);
    for (std::size_t k = 0; k < count; ++k) twice.prefetch(slot_of[k] = hash_of(first + k) >> filter_shift);
    for (std::size_t k = 0; k < count; ++k)
      if (twice.test(slot_of[k])) candidates.push_back(static_cast<std::uint32_t>(first + k));
  }
  // The exact pass, in index order, so the first of each group is the one kept.
  const std::size_t capacity = std::bit_ceil(2 * candidates.size() + 2);
  const int table_shift = 64 - std::bit_width(capacity - 1);
  constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;  // ids are below 2^32 - 1 (scene/LoadOptions.h)
  std::vector<std::uint32_t> table(capacity, kEmpty);
  for (const std::uint32_t i : candidates) {
    for (std::size_t slot = hash_of(i) >> table_shift;; slot = (slot + 1) & (capacity - 1)) {
      const std::uint32_t held = table[slot];
      if (held == kEmpty) {
        table[slot] = i;
        break;
      }
      if (same(held, i)) {
        duplicates.push_back(i);
        break;
      }
    }
  }
  return duplicates;
}

}  // namespace vicinity
