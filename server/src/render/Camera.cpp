#include "render/Camera.h"

#include <cmath>
#include <numbers>

#include "base/InputError.h"

namespace vicinity {

std::optional<Vec3d> up_axis_from_name(std::string_view name) {
  double sign = 1;
  if (!name.empty() && (name.front() == '+' || name.front() == '-')) {
    sign = name.front() == '-' ? -1 : 1;
    name.remove_prefix(1);
  }
  if (name == "x" || name == "X") return Vec3d(sign, 0, 0);
  if (name == "y" || name == "Y") return Vec3d(0, sign, 0);
  if (name == "z" || name == "Z") return Vec3d(0, 0, sign);
  return std::nullopt;
}

CameraParams CameraParams::framing(const Bounds3d& bounds, double aspect, double fov_deg, const Vec3d& up) {
  CameraParams p;
  p.fov_deg = fov_deg;
  p.look_at = bounds.centre();
  const double radius = std::max(0.5 * bounds.diagonal(), 1e-30);
  const double half_fov = 0.5 * fov_deg * std::numbers::pi / 180.0;
  // The bounding sphere fits the vertical and the horizontal field of view with a 10% margin.
  const double fit = std::min(std::tan(half_fov), std::tan(half_fov) * aspect);
  const double distance = 1.1 * radius / std::sin(std::atan(fit));
  // The default view direction (0.9, -1.5, 0.8) in a right-handed frame (e1, e2, up): for up
  // = +-axis k, e1 is axis k+1 and e2 is +-axis k+2, so +z gives (x, y, z) as before.
  const int k = up.x != 0 ? 0 : (up.y != 0 ? 1 : 2);
  const double sign = up[k] < 0 ? -1.0 : 1.0;
  Vec3d e1, e2, e_up;
  e1[(k + 1) % 3] = 1;
  e2[(k + 2) % 3] = sign;
  e_up[k] = sign;
  p.eye = p.look_at + normalize(e1 * 0.9 - e2 * 1.5 + e_up * 0.8) * distance;
  p.up = e_up;
  return p;
}

Camera::Camera(const CameraParams& params, int width, int height) : params_(params) {
  if (!is_finite(params.eye) || !is_finite(params.look_at) || !is_finite(params.up))
    throw InputError("camera: eye, look-at and up must be finite");
  const Vec3d view = params.look_at - params.eye;
  if (!(length(view) > 0)) throw InputError("camera: the eye and the look-at point coincide");
  forward_ = normalize(view);
  const Vec3d side = cross(forward_, params.up);
  if (!(length(side) > 1e-12 * length(params.up))) throw InputError("camera: the up vector is parallel to the view direction");
  right_ = normalize(side);
  up_ = cross(right_, forward_);
  const double aspect = static_cast<double>(width) / height;
  if (params.ortho_height) {
    if (!(*params.ortho_height > 0 && std::isfinite(*params.ortho_height)))
      throw InputError("camera: the orthographic height must be positive");
    half_height_ = 0.5 * *params.ortho_height;
  } else {
    if (!(params.fov_deg > 0 && params.fov_deg < 180)) throw InputError("camera: the field of view must be in (0, 180) degrees");
    half_height_ = std::tan(0.5 * params.fov_deg * std::numbers::pi / 180.0);
  }
  half_width_ = half_height_ * aspect;
  inv_width_ = 1.0 / width;
  inv_height_ = 1.0 / height;
}

void Camera::ray(double px, double py, const Vec3d& origin_shift, Vec3d& origin, Vec3d& direction) const {
  const double sx = (2.0 * px * inv_width_ - 1.0) * half_width_;
  const double sy = (1.0 - 2.0 * py * inv_height_) * half_height_;
  if (params_.ortho_height) {
    origin = (params_.eye - origin_shift) + right_ * sx + up_ * sy;
    direction = forward_;
  } else {
    origin = params_.eye - origin_shift;
    const Vec3d d = forward_ + right_ * sx + up_ * sy;
    direction = d * (1.0 / std::sqrt(dot(d, d)));  // one division, not three
  }
}

}  // namespace vicinity
