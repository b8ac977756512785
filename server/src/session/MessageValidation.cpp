#include "session/MessageValidation.h"

#include <cmath>

#include "base/InputError.h"
#include "render/ColorMap.h"

namespace vicinity::session {

void field_error(const std::string& field, const std::string& message) {
  throw InputError(InputLocation{"message", std::nullopt, std::nullopt, field}, message);
}

namespace {

bool finite(double v) { return std::isfinite(v); }

Vec3d vec(const v1::Vec3& v, const std::string& field) {
  if (!finite(v.x()) || !finite(v.y()) || !finite(v.z())) field_error(field, "must be finite");
  // Far beyond any scene (positions are limited to +-1e30): keeps every later product finite.
  if (std::abs(v.x()) > 1e30 || std::abs(v.y()) > 1e30 || std::abs(v.z()) > 1e30)
    field_error(field, "must be within +-1e30");
  return {v.x(), v.y(), v.z()};
}

std::string names_of(const Scene& scene) {
  std::string names;
  for (const Attribute& a : scene.attributes()) names += (names.empty() ? "" : ", ") + a.name;
  return names.empty() ? "none" : names;
}

}  // namespace

Viewport validate_viewport(std::uint32_t width, std::uint32_t height, const SessionConfig& limits, const std::string& field) {
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  if (width == 0 || height == 0) field_error(field, "viewport must be at least 1x1, got " + size);
  if (width > limits.max_viewport_width || height > limits.max_viewport_height)
    field_error(field, "viewport " + size + " is larger than the server's limit " +
                           std::to_string(limits.max_viewport_width) + "x" + std::to_string(limits.max_viewport_height));
  return {static_cast<int>(width), static_cast<int>(height)};
}

HelloChoice validate_hello(const v1::Hello& hello, const SessionConfig& limits) {
  HelloChoice c;
  c.viewport = validate_viewport(hello.viewport_width(), hello.viewport_height(), limits, "hello.viewport");
  if (hello.preferred_codec() != v1::ZSTD_RGB && hello.preferred_codec() != v1::JPEG)
    field_error("hello.preferred_codec", "unknown codec " + std::to_string(hello.preferred_codec()));
  c.codec = hello.preferred_codec();
  c.jpeg_quality = limits.default_jpeg_quality;
  if (hello.jpeg_quality() != 0) {
    if (hello.jpeg_quality() > 100) field_error("hello.jpeg_quality", "must be 1..100");
    c.jpeg_quality = static_cast<int>(hello.jpeg_quality());
  }
  return c;
}

CameraParams validate_camera(const v1::Camera& camera) {
  CameraParams p;
  if (!camera.has_eye()) field_error("camera.eye", "is required");
  if (!camera.has_target()) field_error("camera.target", "is required");
  p.eye = vec(camera.eye(), "camera.eye");
  p.look_at = vec(camera.target(), "camera.target");
  if (camera.has_up()) p.up = vec(camera.up(), "camera.up");
  if (camera.orthographic()) {
    if (!finite(camera.ortho_height()) || !(camera.ortho_height() > 0))
      field_error("camera.ortho_height", "must be a finite number > 0 for an orthographic camera");
    p.ortho_height = camera.ortho_height();
  } else {
    if (!finite(camera.fov_deg()) || !(camera.fov_deg() > 0) || !(camera.fov_deg() < 180))
      field_error("camera.fov_deg", "must be in (0, 180) degrees, got " + std::to_string(camera.fov_deg()));
    p.fov_deg = camera.fov_deg();
  }
  if (p.eye == p.look_at) field_error("camera.target", "must differ from camera.eye");
  try {
    const Camera check(p, 16, 16);
  } catch (const InputError& e) {
    field_error("camera.up", e.what());
  }
  return p;
}

Crop validate_crop(const v1::Crop& crop, const Scene& scene) {
  Crop c;
  if (crop.has_box()) {
    const Vec3d lo = vec(crop.box().min(), "crop.box.min"), hi = vec(crop.box().max(), "crop.box.max");
    if (!(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z))
      field_error("crop.box", "min must be <= max on every axis (inverted box)");
    c.box = Bounds3d(lo, hi);
  }
  if (crop.has_attribute()) {
    const v1::AttributeCrop& a = crop.attribute();
    if (!scene.find_attribute(a.name()))
      field_error("crop.attribute.name", "no attribute '" + a.name() + "' (the scene has: " + names_of(scene) + ")");
    if (a.labels_size() > 0) {
      const Attribute* attribute = scene.find_attribute(a.name());
      if (!attribute->categorical()) field_error("crop.attribute.labels", "attribute '" + a.name() + "' is numeric: give a range");
      AttributeRange labels;
      labels.name = a.name();
      for (const std::string& label : a.labels()) {
        if (attribute->label_index(label) < 0) field_error("crop.attribute.labels", "no label '" + label + "' in '" + a.name() + "'");
        labels.labels.push_back(label);
      }
      c.attribute = labels;
      return c;
    }
    if (!a.has_range()) field_error("crop.attribute.range", "is required");
    const double lo = a.range().lo(), hi = a.range().hi();
    if (!finite(lo) || !finite(hi) || !(lo <= hi)) field_error("crop.attribute.range", "must be finite with lo <= hi");
    c.attribute = AttributeRange{a.name(), static_cast<float>(lo), static_cast<float>(hi)};
  }
  return c;
}

EdgeSettings validate_edges(const v1::Edges& edges) {
  EdgeSettings e;
  e.enabled = edges.enabled();
  if (!finite(edges.threshold()) || !(edges.threshold() > 0) || edges.threshold() > 1e9)
    field_error("edges.threshold", "must be a finite number > 0 (mean particle radii)");
  e.threshold = static_cast<float>(edges.threshold());
  e.graded = edges.graded();
  if (edges.kernel() != 0 && edges.kernel() != 3 && edges.kernel() != 5) field_error("edges.kernel", "must be 3 or 5");
  e.kernel = edges.kernel() == 0 ? 3 : static_cast<int>(edges.kernel());
  return e;
}

ShadingChoice validate_shading(const v1::Shading& shading, const Scene& scene) {
  ShadingChoice c;
  ShadingSettings& s = c.shading;
  if (!shading.attribute().empty()) {
    if (!scene.find_attribute(shading.attribute()))
      field_error("shading.attribute",
                  "no attribute '" + shading.attribute() + "' (the scene has: " + names_of(scene) + ")");
    s.attribute = shading.attribute();
  }
  if (!shading.colormap().empty()) {
    const auto kind = colormap_from_name(shading.colormap());
    if (!kind)
      field_error("shading.colormap",
                  "unknown colour map '" + shading.colormap() + "'; choose one of " + std::string(kColorMapNames));
    s.mapping.kind = *kind;
  }
  if (shading.has_range()) {
    const double lo = shading.range().lo(), hi = shading.range().hi();
    if (!finite(lo) || !finite(hi) || std::abs(lo) > 3e38 || std::abs(hi) > 3e38)
      field_error("shading.range", "must be finite float values");
    s.mapping.lo = static_cast<float>(lo);
    s.mapping.hi = static_cast<float>(hi);
    s.auto_range = false;
  }
  s.mapping.log_scale = shading.log();
  s.shadows = shading.shadows();
  if (shading.has_light_dir()) {
    const Vec3d d = vec(shading.light_dir(), "shading.light_dir");
    if (d.x == 0 && d.y == 0 && d.z == 0) field_error("shading.light_dir", "must not be zero");
    s.light_direction = d;
  }
  c.ao = shading.ao();
  return c;
}

}  // namespace vicinity::session
