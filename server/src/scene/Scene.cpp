#include "scene/Scene.h"

#include "base/Check.h"

namespace vicinity {

Scene::Scene(SceneData data) : data_(std::move(data)) {
  const std::size_t n = data_.x.size();
  VICINITY_CHECK_EQ(data_.y.size(), n);
  VICINITY_CHECK_EQ(data_.z.size(), n);
  VICINITY_CHECK(data_.radii.empty() || data_.radii.size() == n);
  VICINITY_CHECK(data_.source_ids.empty() || data_.source_ids.size() == n);
  for (const Attribute& a : data_.attributes) VICINITY_CHECK_EQ(a.values.size(), n);
  VICINITY_CHECK(data_.duplicates.empty() || data_.duplicates.back() < n);
}

int Attribute::label_index(std::string_view label) const {
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] == label) return static_cast<int>(i);
  return -1;
}

const Attribute* Scene::find_attribute(std::string_view name) const {
  for (const Attribute& a : data_.attributes)
    if (a.name == name) return &a;
  return nullptr;
}

Bounds3f Scene::local_bounds() const {
  return {Vec3f(data_.bounds.lo - data_.origin), Vec3f(data_.bounds.hi - data_.origin)};
}

std::size_t Scene::memory_bytes() const {
  std::size_t bytes = (data_.x.size() + data_.y.size() + data_.z.size() + data_.radii.size()) * sizeof(float) +
                      (data_.source_ids.size() + data_.duplicates.size()) * sizeof(std::uint32_t);
  for (const Attribute& a : data_.attributes) bytes += a.values.size() * sizeof(float);
  return bytes;
}

}  // namespace vicinity
