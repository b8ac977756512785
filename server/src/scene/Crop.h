// Crop: which particles of a scene take part in rendering and baking: an axis-aligned box (on
// particle centres, absolute coordinates) and/or an attribute range [lo, hi] or, for a
// categorical attribute, a set of its labels, combined with AND.
// select() turns a crop into a CropSelection, a sorted index list over the Scene (never a copy of
// its data); an empty crop selects everything without storing an index per particle.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "math/Bounds3.h"
#include "scene/Scene.h"

namespace vicinity {

struct AttributeRange {
  std::string name;
  float lo = 0.f, hi = 0.f;  // inclusive; NaN values are never inside
  std::vector<std::string> labels{};  // non-empty: keep these labels of a categorical attribute (lo, hi unused)
};

struct Crop {
  std::optional<Bounds3d> box;
  std::optional<AttributeRange> attribute;
  bool empty() const { return !box && !attribute; }
  bool operator==(const Crop& other) const;
};

class CropSelection {
 public:
  static CropSelection all(std::size_t count) { return CropSelection(count, {}); }
  static CropSelection of(std::vector<std::uint32_t> indices) {
    const std::size_t n = indices.size();
    return CropSelection(n, std::move(indices));
  }
  std::size_t size() const { return count_; }
  bool selects_all() const { return indices_.empty() && count_ > 0; }
  // The i-th selected particle's index in the Scene.
  std::uint32_t operator[](std::size_t i) const { return indices_.empty() ? static_cast<std::uint32_t>(i) : indices_[i]; }

 private:
  CropSelection(std::size_t count, std::vector<std::uint32_t> indices) : count_(count), indices_(std::move(indices)) {}
  std::size_t count_;
  std::vector<std::uint32_t> indices_;
};

// Throws InputError when the attribute does not exist (naming the ones that do), the range
// or box is inverted or not finite, or labels are asked of a numeric attribute or are not among
// the attribute's (naming those that are).
CropSelection select(const Scene& scene, const Crop& crop);

// The bounds of the selected particles' spheres (absolute), what a camera framing the crop fits;
// the scene's bounds when the selection is everything, and when it is empty.
Bounds3d selection_bounds(const Scene& scene, const CropSelection& selection);

}  // namespace vicinity
