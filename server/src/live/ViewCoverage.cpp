#include "live/ViewCoverage.h"

namespace vicinity {

void ViewCoverage::measure(const Frame& frame, std::size_t particles, const LiveTextures* textures) {
  const std::span<const std::uint32_t> primitives = frame.primitives;
  if (counts_.size() != particles) counts_.assign(particles, 0);
  visible_.clear();
  std::vector<std::uint32_t>& seen = scratch_;
  seen.clear();
  particle_pixels_ = estimated_pixels_ = 0;
  for (const std::uint32_t p : primitives) {
    if (p >= particles) continue;  // background (kNoParticle)
    if (counts_[p]++ == 0) seen.push_back(p);
  }
  for (const std::uint32_t p : seen) {
    const std::uint32_t pixels = counts_[p];
    counts_[p] = 0;
    visible_.emplace_back(p, pixels);
    particle_pixels_ += pixels;
    if (textures) estimated_pixels_ += textures->level(p) != LiveTextures::Level::none ? pixels : 0;
  }
  // The renderer's own count: a sample is final when all four texels its lookup read are.
  if (particle_pixels_ == 0) converged_ = 1;
  else if (!textures || frame.live_samples == 0) converged_ = 0;
  else converged_ = static_cast<double>(frame.live_exact_samples) / static_cast<double>(frame.live_samples);
}

}  // namespace vicinity
