#include "live/ViewCoverage.h"

#include "render/Frame.h"

namespace vicinity {

void ViewCoverage::measure(std::span<const std::uint32_t> primitives, std::size_t particles, const LiveTextures* textures) {
  if (counts_.size() != particles) counts_.assign(particles, 0);
  visible_.clear();
  std::vector<std::uint32_t>& seen = scratch_;
  seen.clear();
  particle_pixels_ = converged_pixels_ = estimated_pixels_ = 0;
  for (const std::uint32_t p : primitives) {
    if (p >= particles) continue;  // background (kNoParticle)
    if (counts_[p]++ == 0) seen.push_back(p);
  }
  for (const std::uint32_t p : seen) {
    const std::uint32_t pixels = counts_[p];
    counts_[p] = 0;
    visible_.emplace_back(p, pixels);
    particle_pixels_ += pixels;
    if (!textures) continue;
    const LiveTextures::Level level = textures->level(p);
    converged_pixels_ += level == LiveTextures::Level::full ? pixels : 0;
    estimated_pixels_ += level != LiveTextures::Level::none ? pixels : 0;
  }
}

}  // namespace vicinity
