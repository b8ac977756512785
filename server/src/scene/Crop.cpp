#include "scene/Crop.h"

#include <cmath>

#include "base/InputError.h"

namespace vicinity {

bool Crop::operator==(const Crop& other) const {
  const auto same_box = [](const std::optional<Bounds3d>& a, const std::optional<Bounds3d>& b) {
    return a.has_value() == b.has_value() && (!a || (a->lo == b->lo && a->hi == b->hi));
  };
  const auto same_range = [](const std::optional<AttributeRange>& a, const std::optional<AttributeRange>& b) {
    return a.has_value() == b.has_value() &&
           (!a || (a->name == b->name && a->lo == b->lo && a->hi == b->hi && a->labels == b->labels));
  };
  return same_box(box, other.box) && same_range(attribute, other.attribute);
}

CropSelection select(const Scene& scene, const Crop& crop) {
  if (crop.empty() && scene.keeps_duplicates()) return CropSelection::all(scene.size());
  const Attribute* attribute = nullptr;
  if (crop.attribute) {
    attribute = scene.find_attribute(crop.attribute->name);
    if (!attribute) {
      std::string names;
      for (const Attribute& a : scene.attributes()) names += (names.empty() ? "" : ", ") + a.name;
      throw InputError("crop: no attribute '" + crop.attribute->name + "' (the scene has: " +
                       (names.empty() ? "none" : names) + ")");
    }
    if (crop.attribute->labels.empty() && !(crop.attribute->lo <= crop.attribute->hi))
      throw InputError("crop: attribute range of '" + crop.attribute->name + "' must have lo <= hi");
  }
  // For a label crop: which of the attribute's label indices are kept.
  std::vector<bool> kept_labels;
  if (attribute && !crop.attribute->labels.empty()) {
    if (!attribute->categorical())
      throw InputError("crop: attribute '" + attribute->name + "' is numeric, not categorical: give a range NAME:LO:HI");
    kept_labels.assign(attribute->labels.size(), false);
    for (const std::string& label : crop.attribute->labels) {
      const int index = attribute->label_index(label);
      if (index < 0) {
        std::string names;
        for (const std::string& l : attribute->labels) names += (names.empty() ? "" : ", ") + l;
        throw InputError("crop: attribute '" + attribute->name + "' has no label '" + label + "' (its labels: " + names + ")");
      }
      kept_labels[static_cast<std::size_t>(index)] = true;
    }
  }
  if (crop.box && (!is_finite(crop.box->lo) || !is_finite(crop.box->hi) || crop.box->empty()))
    throw InputError("crop: the box must be finite with lo <= hi on every axis");

  // Box test in the scene's local frame, in double, so a crop at 1e6 is as exact as one at 0.
  const Bounds3d local_box = crop.box ? Bounds3d(crop.box->lo - scene.origin(), crop.box->hi - scene.origin()) : Bounds3d();
  std::vector<std::uint32_t> indices;
  // Exact duplicates are left out (traced once, as the first of their group) unless kept.
  const std::span<const std::uint32_t> duplicates = scene.keeps_duplicates() ? std::span<const std::uint32_t>() : scene.duplicates();
  std::size_t next_duplicate = 0;
  for (std::size_t i = 0; i < scene.size(); ++i) {
    if (next_duplicate < duplicates.size() && duplicates[next_duplicate] == i) {
      ++next_duplicate;
      continue;
    }
    if (crop.box && !local_box.contains(Vec3d(scene.local_position(i)))) continue;
    if (attribute) {
      const float v = attribute->values[i];
      if (!kept_labels.empty()) {
        if (!(v >= 0.f && v < static_cast<float>(kept_labels.size())) || !kept_labels[static_cast<std::size_t>(v)]) continue;
      } else if (!(v >= crop.attribute->lo && v <= crop.attribute->hi)) {
        continue;  // NaN is outside
      }
    }
    indices.push_back(static_cast<std::uint32_t>(i));
  }
  if (indices.size() == scene.size()) return CropSelection::all(scene.size());
  return CropSelection::of(std::move(indices));
}

}  // namespace vicinity

namespace vicinity {

Bounds3d selection_bounds(const Scene& scene, const CropSelection& selection) {
  if (selection.selects_all() || selection.size() == 0) return scene.bounds();
  Bounds3d b;
  for (std::size_t i = 0; i < selection.size(); ++i) {
    const std::uint32_t p = selection[i];
    const Vec3d c = scene.position(p);
    const double r = scene.radius(p);
    b.extend(c - Vec3d(r, r, r));
    b.extend(c + Vec3d(r, r, r));
  }
  return b;
}

}  // namespace vicinity
