// ViewCoverage: what one frame saw of a crop, for its live bake: the primitives its pixels hit
// with their pixel counts (the bake's ViewHint), the share of those pixels whose particle has
// at least an estimate, and the share of the frame's samples whose texels were all final (the
// frame's LiveAo: 1 means the pixels are what the converged bake gives). One per session,
// reused frame after frame: O(pixels) per frame, no allocation once warm.
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "math/Vec3.h"
#include "render/Frame.h"
#include "textures/LiveTextures.h"

namespace vicinity {

// One view's hint: the particles its last frame hit, with their pixel counts, its camera, and
// the texels it read that were not final yet (with_demand: the frame read live textures; a
// frame before the bake existed did not).
struct ViewHint {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> visible;  // (primitive, pixels)
  Vec3d eye;
  std::vector<TexelDemand> demand;
  bool with_demand = false;
};

class ViewCoverage {
 public:
  // `frame`: rendered with keep_primitives (and with `textures` when they exist); `particles`:
  // the BVH's size; `textures`: the live bake's (null: not built yet, nothing converged).
  void measure(const Frame& frame, std::size_t particles, const LiveTextures* textures);

  const std::vector<std::pair<std::uint32_t, std::uint32_t>>& visible() const { return visible_; }  // (primitive, pixels)
  // The live bake's hint from the frame just measured, seen from `eye` (the BVH's frame).
  ViewHint hint(const Frame& frame, const Vec3d& eye) const { return {visible_, eye, frame.live_demand, frame.live_samples > 0}; }
  std::uint64_t particle_pixels() const { return particle_pixels_; }
  double converged() const { return converged_; }  // 1 for a frame with no particle
  double estimated() const { return fraction(estimated_pixels_); }

 private:
  double fraction(std::uint64_t pixels) const {
    return particle_pixels_ == 0 ? 1.0 : static_cast<double>(pixels) / static_cast<double>(particle_pixels_);
  }
  std::vector<std::uint32_t> counts_;  // per primitive, zero between frames
  std::vector<std::pair<std::uint32_t, std::uint32_t>> visible_;
  std::vector<std::uint32_t> scratch_;  // the primitives seen, in pixel order
  std::uint64_t particle_pixels_ = 0, estimated_pixels_ = 0;
  double converged_ = 1;
};

}  // namespace vicinity
