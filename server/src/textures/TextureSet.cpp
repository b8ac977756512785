// TextureSet (TextureSet.h): lookups, the storage names and the set from its flat form (a cache's).
// The Builder, which turns rows into a set, is TextureSetBuilder.cpp.
#include "textures/TextureSet.h"

#include <memory>
#include <span>
#include <string>
#include <utility>

#include "base/InputError.h"
#include "textures/Bilinear.h"

namespace vicinity {

float TextureSet::lookup(std::size_t index, float u, float v) const {
  const int r = resolution_of_[index];
  // A codeword (r = 0) reads the codebook; sets of full or compact storage never take this branch.
  if (r == 0) [[unlikely]]
    return bilinear::lookup8(codebook_.data() + std::size_t{relative_[index]} * static_cast<std::size_t>(resolution_ * resolution_), resolution_, u, v) *
           (1.f / 255.f);
  return bilinear::lookup8(block_base_[index >> block_shift_] + relative_[index], r, u, v) * (1.f / 255.f);
}

float TextureSet::lookup_light(std::size_t index, float u, float v) const {
  const int res = resolution_;
  const std::uint8_t* t = light_texels_.data() + index * static_cast<std::size_t>(res) * static_cast<std::size_t>(res);
  return bilinear::lookup8(t, res, u, v) * (light_max_ / 255.f);
}

const char* to_string(TextureStorage storage) {
  switch (storage) {
    case TextureStorage::kCompact: return "compact";
    case TextureStorage::kCodebook: return "codebook";
    case TextureStorage::kFull: break;
  }
  return "full";
}

std::optional<TextureStorage> texture_storage_from_name(std::string_view name) {
  if (name == "compact") return TextureStorage::kCompact;
  if (name == "codebook") return TextureStorage::kCodebook;
  if (name == "full") return TextureStorage::kFull;
  return std::nullopt;
}

TextureSet TextureSet::from_flat(const std::string& what, int resolution, std::vector<std::uint8_t> resolution_of,
                                 std::unique_ptr<std::uint8_t[]> texels, std::size_t texel_bytes, float light_max,
                                 std::vector<std::uint8_t> light_texels, std::vector<std::uint8_t> codebook,
                                 std::span<const std::uint16_t> codewords) {
  if (resolution < 1 || resolution > 255) throw InputError(what + ": resolution " + std::to_string(resolution) + " is out of range");
  TextureSet set;
  set.resolution_ = resolution;
  set.reduced_resolution_ = resolution % 4 == 0 && resolution >= 16 ? resolution / 4 : 0;
  set.compact_resolution_ = compact_resolution_for(resolution);
  const std::size_t full = static_cast<std::size_t>(resolution) * static_cast<std::size_t>(resolution);
  set.block_shift_ = 0;  // as the Builder's: the largest block whose offsets fit 16 bits
  while (set.block_shift_ < 8 && ((std::size_t{2} << set.block_shift_) - 1) * full <= 65535u) ++set.block_shift_;
  const std::size_t count = resolution_of.size();
  set.relative_.resize(count);
  set.block_base_.reserve((count >> set.block_shift_) + 1);
  if (codebook.size() % full != 0)
    throw InputError(what + ": a codebook of " + std::to_string(codebook.size()) + " bytes is not whole codewords of " + std::to_string(full));
  const std::size_t words = codebook.size() / full;
  std::size_t at = 0, next_codeword = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const int r = resolution_of[k];
    if (r == 0) {  // a codeword: no texels of its own
      if (next_codeword == codewords.size() || codewords[next_codeword] >= words)
        throw InputError(what + ": particle " + std::to_string(k) + " is a codeword the codebook (" + std::to_string(words) +
                         " words) does not hold");
      if ((k & ((std::size_t{1} << set.block_shift_) - 1)) == 0) set.block_base_.push_back(texels.get() + at);
      set.relative_[k] = codewords[next_codeword++];
      ++set.counts_.codeword;
      continue;
    }
    if (r == 1) ++set.counts_.one;
    else if (r == set.reduced_resolution_ && r > 0) ++set.counts_.reduced;
    else if (r == set.compact_resolution_ && r > 0) ++set.counts_.compact;
    else if (r == resolution) ++set.counts_.full;
    else throw InputError(what + ": particle " + std::to_string(k) + " has a texture of resolution " + std::to_string(r));
    if ((k & ((std::size_t{1} << set.block_shift_) - 1)) == 0) set.block_base_.push_back(texels.get() + at);
    set.relative_[k] = static_cast<std::uint16_t>(texels.get() + at - set.block_base_.back());
    at += static_cast<std::size_t>(r) * static_cast<std::size_t>(r);
    if (at > texel_bytes) break;
  }
  if (at != texel_bytes)
    throw InputError(what + ": the resolution table needs " + std::to_string(at) + " texels, the texel block has " +
                     std::to_string(texel_bytes));
  if (next_codeword != codewords.size())
    throw InputError(what + ": the resolution table has " + std::to_string(next_codeword) + " codeword particles, the list " +
                     std::to_string(codewords.size()));
  if (!light_texels.empty() && light_texels.size() != count * full)
    throw InputError(what + ": the light plane has " + std::to_string(light_texels.size()) + " texels, not " +
                     std::to_string(count * full));
  if (set.block_base_.empty()) set.block_base_.push_back(nullptr);
  set.resolution_of_ = std::move(resolution_of);
  set.slab_size_ = set.slab_used_ = set.slab_bytes_ = texel_bytes;
  set.slabs_.push_back(std::move(texels));
  set.has_light_ = !light_texels.empty();
  set.light_max_ = set.has_light_ ? light_max : 0.f;
  set.light_texels_ = std::move(light_texels);
  set.codebook_ = std::move(codebook);
  return set;
}

}  // namespace vicinity
