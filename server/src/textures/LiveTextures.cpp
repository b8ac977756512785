#include "textures/LiveTextures.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "base/Check.h"
#include "textures/Bilinear.h"

namespace vicinity {

LiveTextures::LiveTextures(std::size_t particles, int resolution, int estimate_resolution, float gamma, float bound)
    : particles_(particles), resolution_(resolution), estimate_resolution_(estimate_resolution),
      inv_gamma_(gamma > 0.f ? 1.f / gamma : 1.f), inv_bound_(bound > 0.f ? 1.f / bound : 1.f),
      levels_(std::make_unique<std::atomic<std::uint8_t>[]>(particles)),
      full_(std::make_unique_for_overwrite<std::uint8_t[]>(particles * static_cast<std::size_t>(resolution) * resolution)),
      estimates_(std::make_unique_for_overwrite<std::uint8_t[]>(particles * static_cast<std::size_t>(estimate_resolution) *
                                                                estimate_resolution)) {
  VICINITY_CHECK(resolution >= 1 && estimate_resolution >= 1);
  for (std::size_t k = 0; k < particles; ++k) levels_[k].store(0, std::memory_order_relaxed);
}

std::size_t LiveTextures::bytes_for(std::size_t particles, int resolution, int estimate_resolution) {
  return particles * (1 + static_cast<std::size_t>(resolution) * resolution + static_cast<std::size_t>(estimate_resolution) * estimate_resolution);
}

void LiveTextures::note_published(std::span<const float> ao) {
  float hi = 0.f;
  for (const float v : ao) hi = std::max(hi, v);
  std::uint32_t seen = max_bits_.load(std::memory_order_relaxed);
  // Non-negative floats order like their bit patterns.
  while (std::bit_cast<std::uint32_t>(hi) > seen && !max_bits_.compare_exchange_weak(seen, std::bit_cast<std::uint32_t>(hi))) {
  }
}

namespace {
void encode(std::span<const float> ao, float inv_bound, float inv_gamma, std::uint8_t* out, std::uint64_t& sum) {
  for (std::size_t k = 0; k < ao.size(); ++k) {
    const float unit = std::clamp(ao[k] * inv_bound, 0.f, 1.f);  // NaN -> 0
    const auto q = static_cast<std::uint8_t>(std::min(255.f, std::pow(unit, inv_gamma) * 255.f + 0.5f));
    out[k] = q;
    sum += q;
  }
}
}  // namespace

void LiveTextures::publish_estimate(std::uint32_t prim, std::span<const float> ao) {
  const std::size_t texels = static_cast<std::size_t>(estimate_resolution_) * estimate_resolution_;
  VICINITY_CHECK(prim < particles_ && ao.size() == texels);
  if (levels_[prim].load(std::memory_order_relaxed) != 0) return;  // already has a texture
  std::uint64_t sum = 0;
  encode(ao, inv_bound_, inv_gamma_, estimates_.get() + prim * texels, sum);
  note_published(ao);
  mean_sum_.fetch_add(sum / texels, std::memory_order_relaxed);
  mean_count_.fetch_add(1, std::memory_order_relaxed);
  levels_[prim].store(static_cast<std::uint8_t>(Level::estimate), std::memory_order_release);
}

void LiveTextures::publish_full(std::uint32_t prim, std::span<const float> ao) {
  const std::size_t texels = static_cast<std::size_t>(resolution_) * resolution_;
  VICINITY_CHECK(prim < particles_ && ao.size() == texels);
  if (levels_[prim].load(std::memory_order_relaxed) == static_cast<std::uint8_t>(Level::full)) return;
  const bool had_estimate = levels_[prim].load(std::memory_order_relaxed) == static_cast<std::uint8_t>(Level::estimate);
  std::uint64_t sum = 0;
  encode(ao, inv_bound_, inv_gamma_, full_.get() + prim * texels, sum);
  note_published(ao);
  if (!had_estimate) {
    mean_sum_.fetch_add(sum / texels, std::memory_order_relaxed);
    mean_count_.fetch_add(1, std::memory_order_relaxed);
  }
  levels_[prim].store(static_cast<std::uint8_t>(Level::full), std::memory_order_release);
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

float LiveTextures::Sampler::lookup(std::uint32_t prim, float u, float v) const {
  const LiveTextures& t = *textures_;
  switch (t.level(prim)) {
    case Level::full: {
      const int res = t.resolution_;
      return std::min(1.f, bilinear::lookup8(t.full_.get() + prim * static_cast<std::size_t>(res) * res, res, u, v) * gain_);
    }
    case Level::estimate: {
      const int res = t.estimate_resolution_;
      return std::min(1.f, bilinear::lookup8(t.estimates_.get() + prim * static_cast<std::size_t>(res) * res, res, u, v) * gain_);
    }
    case Level::none:
      break;
  }
  return unknown_;
}

}  // namespace vicinity
