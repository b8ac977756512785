#include "textures/LiveTextures.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "textures/TexelMask.h"
#include "base/Check.h"
#include "textures/Bilinear.h"

namespace vicinity {

LiveTextures::LiveTextures(std::size_t particles, int resolution, int estimate_resolution, float gamma, float bound)
    : particles_(particles), resolution_(resolution), estimate_resolution_(estimate_resolution),
      inv_gamma_(gamma > 0.f ? 1.f / gamma : 1.f), inv_bound_(bound > 0.f ? 1.f / bound : 1.f),
      levels_(std::make_unique<std::atomic<std::uint8_t>[]>(particles)), mask_words_(texel_mask::words(resolution)),
      full_(std::make_unique_for_overwrite<std::uint8_t[]>(particles * static_cast<std::size_t>(resolution) * resolution)),
      estimates_(std::make_unique_for_overwrite<std::uint8_t[]>(particles * static_cast<std::size_t>(estimate_resolution) *
                                                                estimate_resolution)),
      masks_(std::make_unique_for_overwrite<std::uint64_t[]>(particles * mask_words_)) {
  VICINITY_CHECK(resolution >= 1 && estimate_resolution >= 1);
  for (std::size_t k = 0; k < particles; ++k) levels_[k].store(0, std::memory_order_relaxed);
}

std::size_t LiveTextures::bytes_for(std::size_t particles, int resolution, int estimate_resolution) {
  return particles * (1 + static_cast<std::size_t>(resolution) * resolution + static_cast<std::size_t>(estimate_resolution) * estimate_resolution +
                      texel_mask::words(resolution) * sizeof(std::uint64_t));
}

void LiveTextures::note_published(std::span<const float> ao) {
  float hi = 0.f;
  for (const float v : ao) hi = std::max(hi, v);
  std::uint32_t seen = max_bits_.load(std::memory_order_relaxed);
  // Non-negative floats order like their bit patterns.
  while (std::bit_cast<std::uint32_t>(hi) > seen && !max_bits_.compare_exchange_weak(seen, std::bit_cast<std::uint32_t>(hi))) {
  }
}

void LiveTextures::note_published(std::span<const float> ao, std::span<const std::uint64_t> texels) {
  float hi = 0.f;
  for (std::size_t k = 0; k < ao.size(); ++k)
    if (texel_mask::test(texels, static_cast<int>(k))) hi = std::max(hi, ao[k]);
  note_published(std::span<const float>(&hi, 1));
}

std::uint8_t LiveTextures::encode(float ao) const {
  const float unit = std::clamp(ao * inv_bound_, 0.f, 1.f);  // NaN -> 0
  return static_cast<std::uint8_t>(std::min(255.f, std::pow(unit, inv_gamma_) * 255.f + 0.5f));
}

namespace {
// A partial slot's texels change while renders read them: atomic bytes (plain moves on x86).
void store_texel(std::uint8_t& texel, std::uint8_t value) { std::atomic_ref<std::uint8_t>(texel).store(value, std::memory_order_relaxed); }
std::uint8_t load_texel(const std::uint8_t& texel) {
  return std::atomic_ref<std::uint8_t>(const_cast<std::uint8_t&>(texel)).load(std::memory_order_relaxed);
}
}  // namespace

void LiveTextures::publish_estimate(std::uint32_t prim, std::span<const float> ao) {
  const std::size_t texels = static_cast<std::size_t>(estimate_resolution_) * estimate_resolution_;
  VICINITY_CHECK(prim < particles_ && ao.size() == texels);
  if (levels_[prim].load(std::memory_order_relaxed) != 0) return;  // already has a texture
  std::uint64_t sum = 0;
  std::uint8_t* const slot = estimates_.get() + prim * texels;
  for (std::size_t k = 0; k < texels; ++k) sum += slot[k] = encode(ao[k]);
  note_published(ao);
  mean_sum_.fetch_add(sum / texels, std::memory_order_relaxed);
  mean_count_.fetch_add(1, std::memory_order_relaxed);
  levels_[prim].store(static_cast<std::uint8_t>(Level::estimate), std::memory_order_release);
}

void LiveTextures::publish_full(std::uint32_t prim, std::span<const float> ao) {
  const std::size_t texels = static_cast<std::size_t>(resolution_) * resolution_;
  VICINITY_CHECK(prim < particles_ && ao.size() == texels);
  const auto level = static_cast<Level>(levels_[prim].load(std::memory_order_relaxed));
  if (level == Level::full) return;
  std::uint64_t sum = 0;
  std::uint8_t* const slot = full_.get() + prim * texels;
  for (std::size_t k = 0; k < texels; ++k) {
    const std::uint8_t q = encode(ao[k]);
    store_texel(slot[k], q);  // a partial slot may be read meanwhile
    sum += q;
  }
  note_published(ao);
  if (level == Level::none) {
    mean_sum_.fetch_add(sum / texels, std::memory_order_relaxed);
    mean_count_.fetch_add(1, std::memory_order_relaxed);
  }
  levels_[prim].store(static_cast<std::uint8_t>(Level::full), std::memory_order_release);
}

void LiveTextures::publish_partial(std::uint32_t prim, std::span<const float> ao, std::span<const std::uint64_t> texels) {
  const int res = resolution_;
  const std::size_t count = static_cast<std::size_t>(res) * res;
  VICINITY_CHECK(prim < particles_ && ao.size() == count && texels.size() == mask_words_);
  const auto level = static_cast<Level>(levels_[prim].load(std::memory_order_relaxed));
  if (level == Level::full) return;
  std::uint8_t* const slot = full_.get() + prim * count;
  std::uint64_t* const mask = masks_.get() + prim * mask_words_;
  if (level == Level::partial) {
    for (std::size_t k = 0; k < count; ++k)
      if (texel_mask::test(texels, static_cast<int>(k))) store_texel(slot[k], encode(ao[k]));
    for (std::size_t w = 0; w < mask_words_; ++w)
      std::atomic_ref<std::uint64_t>(mask[w]).fetch_or(texels[w], std::memory_order_release);
    note_published(ao, texels);
    return;
  }
  // The first exact texels: nobody reads the slot yet. Elsewhere it shows the estimate at the
  // texel's centre, or (no estimate yet) the mean of the exact texels.
  const std::uint8_t* const estimate = estimates_.get() + prim * static_cast<std::size_t>(estimate_resolution_) * estimate_resolution_;
  std::uint64_t exact_sum = 0, exact_count = 0;
  for (std::size_t k = 0; k < count; ++k)
    if (texel_mask::test(texels, static_cast<int>(k))) exact_sum += slot[k] = encode(ao[k]), ++exact_count;
  const auto fill = static_cast<std::uint8_t>(exact_count > 0 ? (exact_sum + exact_count / 2) / exact_count : 0);
  std::uint64_t sum = 0;
  for (std::size_t k = 0; k < count; ++k) {
    if (!texel_mask::test(texels, static_cast<int>(k)))
      slot[k] = level == Level::estimate ? static_cast<std::uint8_t>(bilinear::lookup8(estimate, estimate_resolution_,
                                                                                           (static_cast<float>(k % res) + 0.5f) / res,
                                                                                           (static_cast<float>(k / res) + 0.5f) / res) + 0.5f)
                                         : fill;
    sum += slot[k];
  }
  std::copy(texels.begin(), texels.end(), mask);
  note_published(ao, texels);
  if (level == Level::none) {
    mean_sum_.fetch_add(sum / count, std::memory_order_relaxed);
    mean_count_.fetch_add(1, std::memory_order_relaxed);
  }
  levels_[prim].store(static_cast<std::uint8_t>(Level::partial), std::memory_order_release);
}

void LiveTextures::publish_provisional(std::uint32_t prim, std::span<const float> ao) {
  const std::size_t count = static_cast<std::size_t>(resolution_) * resolution_;
  VICINITY_CHECK(prim < particles_ && ao.size() == count);
  if (levels_[prim].load(std::memory_order_relaxed) != 0) return;  // already has a texture
  std::uint8_t* const slot = full_.get() + prim * count;
  for (std::size_t k = 0; k < count; ++k) slot[k] = encode(ao[k]);
  std::fill_n(masks_.get() + prim * mask_words_, mask_words_, std::uint64_t{0});
  note_published(ao);
  levels_[prim].store(static_cast<std::uint8_t>(Level::partial), std::memory_order_release);
}

LiveTextures::Sampler LiveTextures::sampler() const {
  Sampler s;
  s.textures_ = this;
  const float hi = std::bit_cast<float>(max_bits_.load(std::memory_order_relaxed));
  // The brightest value so far maps to 1, as TextureSet's quantisation by the set's maximum.
  const float hi_unit = std::pow(std::clamp(hi * inv_bound_, 0.f, 1.f), inv_gamma_);
  s.gain_ = hi_unit > 0.f ? 1.f / (255.f * hi_unit) : 0.f;
  const std::uint64_t count = mean_count_.load(std::memory_order_relaxed);
  s.unknown_ = count > 0 ? std::min(1.f, static_cast<float>(mean_sum_.load(std::memory_order_relaxed) / count) * s.gain_) : 1.f;
  return s;
}

float LiveTextures::Sampler::lookup(std::uint32_t prim, float u, float v, std::uint32_t* missing) const {
  const LiveTextures& t = *textures_;
  const int res = t.resolution_;
  const std::uint8_t* const full = t.full_.get() + prim * static_cast<std::size_t>(res) * res;
  const Level level = t.level(prim);
  if (missing) *missing = kExact;
  switch (level) {
    case Level::full:
      return std::min(1.f, bilinear::lookup8(full, res, u, v) * gain_);
    case Level::partial: {
      if (missing) {
        const int base = bilinear::footprint_base(res, u, v);
        const std::uint64_t* const mask = t.masks_.get() + prim * t.mask_words_;
        for (const int k : bilinear::footprint_texels(res, base).texels) {
          const std::uint64_t word = std::atomic_ref<std::uint64_t>(const_cast<std::uint64_t&>(mask[k / 64])).load(std::memory_order_acquire);
          if (!((word >> (k % 64)) & 1u)) *missing = static_cast<std::uint32_t>(base);
        }
      }
      return std::min(1.f, bilinear::lookup_with([full](int k) { return load_texel(full[k]); }, res, u, v) * gain_);
    }
    case Level::estimate: {
      if (missing) *missing = static_cast<std::uint32_t>(bilinear::footprint_base(res, u, v));
      const int e = t.estimate_resolution_;
      return std::min(1.f, bilinear::lookup8(t.estimates_.get() + prim * static_cast<std::size_t>(e) * e, e, u, v) * gain_);
    }
    case Level::none:
      break;
  }
  if (missing) *missing = static_cast<std::uint32_t>(bilinear::footprint_base(res, u, v));
  return unknown_;
}

}  // namespace vicinity
