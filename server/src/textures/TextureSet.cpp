#include "textures/TextureSet.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "base/Check.h"

namespace vicinity {

float TextureSet::lookup(std::size_t index, float u, float v) const {
  const std::uint8_t* t = texels_.data() + offsets_[index];
  const int res = resolution_of_[index];
  if (res == 1) return t[0] * (1.f / 255.f);
  // Texel centres at (i + 0.5) / res: x, y are positions in texel units from the first centre.
  const float x = u * res - 0.5f, y = v * res - 0.5f;
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  const float fx = x - fx0, fy = y - fy0;
  int i0 = static_cast<int>(fx0) % res;
  if (i0 < 0) i0 += res;
  const int i1 = i0 + 1 == res ? 0 : i0 + 1;                     // wraps in longitude
  const int j0 = std::clamp(static_cast<int>(fy0), 0, res - 1);  // clamps in latitude
  const int j1 = std::clamp(static_cast<int>(fy0) + 1, 0, res - 1);
  const float a = t[j0 * res + i0], b = t[j0 * res + i1], c = t[j1 * res + i0], d = t[j1 * res + i1];
  const float top = a + (b - a) * fx, bottom = c + (d - c) * fx;
  return (top + (bottom - top) * fy) * (1.f / 255.f);
}

TextureSet::Builder::Builder(int resolution, std::size_t count, float gamma, float ao_max, int constant_tolerance)
    : resolution_(resolution), count_(count), tolerance_(constant_tolerance), building_(std::make_unique<TextureSet>()) {
  VICINITY_CHECK(resolution >= 1 && resolution <= 255);
  inv_gamma_ = gamma > 0.f ? 1.f / gamma : 1.f;
  // Quantise by the set's maximum after gamma; an all-zero set stays all zero.
  const float max_after_gamma = ao_max > 0.f ? std::pow(ao_max, inv_gamma_) : 0.f;
  scale_ = max_after_gamma > 0.f ? 255.f / max_after_gamma : 0.f;
  building_->resolution_ = resolution;
  building_->resolution_of_.reserve(count);
  building_->offsets_.reserve(count);
  row_.resize(static_cast<std::size_t>(resolution) * resolution);
}

void TextureSet::Builder::add_rows(std::span<const float> ao) {
  const std::size_t texels = row_.size();
  VICINITY_CHECK_EQ(ao.size() % texels, 0u);
  TextureSet& set = *building_;
  for (std::size_t r = 0; r < ao.size() / texels; ++r) {
    int sum = 0;
    for (std::size_t k = 0; k < texels; ++k) {
      const float value = std::max(0.f, ao[r * texels + k]);  // NaN -> 0
      const float q = std::min(255.f, std::pow(value, inv_gamma_) * scale_ + 0.5f);
      row_[k] = static_cast<std::uint8_t>(q);
      sum += row_[k];
    }
    const int mean = static_cast<int>((sum + static_cast<int>(texels / 2)) / static_cast<int>(texels));
    const bool constant = tolerance_ >= 0 && std::all_of(row_.begin(), row_.end(), [&](std::uint8_t q) {
                            return std::abs(static_cast<int>(q) - mean) <= tolerance_;
                          });
    set.offsets_.push_back(set.texels_.size());
    if (constant) {
      set.resolution_of_.push_back(1);
      set.texels_.push_back(static_cast<std::uint8_t>(mean));
    } else {
      set.resolution_of_.push_back(static_cast<std::uint8_t>(resolution_));
      set.texels_.insert(set.texels_.end(), row_.begin(), row_.end());
    }
  }
}

TextureSet TextureSet::Builder::finish() && {
  VICINITY_CHECK_EQ(building_->resolution_of_.size(), count_);
  building_->texels_.shrink_to_fit();
  return std::move(*building_);
}

}  // namespace vicinity
