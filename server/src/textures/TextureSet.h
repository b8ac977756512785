// TextureSet: baked vicinity shading in memory, for rendering: per particle (in the order of the
// BVH's primitives, i.e. of the crop's particles) an 8-bit texture, and a resolution table. The
// texels are linear ambient-occlusion values after the set's gamma correction, quantised by the
// set's maximum (so the brightest texel of the set is 255); a particle whose texture is nearly
// constant is kept as one texel (adaptive resolution). lookup() is bilinear, wrapped in u and
// clamped in v, with texel centres at ((i + 0.5) / res, (j + 0.5) / res).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace vicinity {

class TextureSet {
 public:
  TextureSet() = default;
  std::size_t size() const { return resolution_of_.size(); }
  int resolution() const { return resolution_; }
  bool empty() const { return resolution_of_.empty(); }
  // Ambient factor in [0, 1] of particle `index` at (u, v).
  float lookup(std::size_t index, float u, float v) const;
  int resolution_of(std::size_t index) const { return resolution_of_[index]; }
  std::size_t memory_bytes() const {
    return texels_.size() + resolution_of_.size() + offsets_.size() * sizeof(std::uint64_t);
  }
  std::size_t full_resolution_bytes() const { return resolution_of_.size() * static_cast<std::size_t>(resolution_) * resolution_; }

  // Builds a set from linear AO rows (res * res floats each, the file's layout) streamed in order.
  class Builder {
   public:
    // `constant_tolerance`: a texture whose 8-bit texels all lie within this many steps of their
    // mean is stored as that one value (0 keeps only exactly constant ones; < 0 disables it).
    Builder(int resolution, std::size_t count, float gamma, float ao_max, int constant_tolerance = 0);
    void add_rows(std::span<const float> ao);  // whole rows
    TextureSet finish() &&;  // CHECKs that `count` rows were added

   private:
    int resolution_;
    std::size_t count_;
    float inv_gamma_, scale_;
    int tolerance_;
    std::vector<std::uint8_t> row_;
    std::unique_ptr<TextureSet> building_;
  };

 private:
  int resolution_ = 0;
  std::vector<std::uint8_t> texels_;
  std::vector<std::uint8_t> resolution_of_;  // per particle: resolution_, or 1 when constant
  std::vector<std::uint64_t> offsets_;       // per particle: first texel in texels_
};

}  // namespace vicinity
