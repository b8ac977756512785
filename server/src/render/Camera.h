// Camera: pinhole (eye, look-at, up, vertical field of view) or orthographic (view height),
// generating primary rays in double precision so that a camera 1e4 scene sizes away, or a
// scene far from the origin, loses nothing before the renderer re-bases the ray near the data.
#pragma once

#include <optional>
#include <string_view>

#include "math/Bounds3.h"
#include "math/Vec3.h"

namespace vicinity {

struct CameraParams {
  Vec3d eye{0, 0, 5};
  Vec3d look_at{0, 0, 0};
  Vec3d up{0, 0, 1};
  double fov_deg = 40.0;                // vertical, for the pinhole camera
  std::optional<double> ortho_height;   // set: orthographic, with this view height in scene units

  bool operator==(const CameraParams&) const = default;

  // A view of the whole of `bounds`, from the front-right-above as OVITO's default perspective
  // view, filling about 90% of the smaller image dimension. `up` is a signed axis (the scene's
  // up: +z by default, +y for data with gravity along -y); the view is the +z one rotated so
  // that +z goes to `up`.
  static CameraParams framing(const Bounds3d& bounds, double aspect, double fov_deg = 40.0, const Vec3d& up = {0, 0, 1});
};

// "x", "y", "z", "+y", "-z", ... as a unit axis vector; nullopt for anything else.
std::optional<Vec3d> up_axis_from_name(std::string_view name);

class Camera {
 public:
  // Throws InputError for eye == look-at, up parallel to the view, fov outside (0, 180) or a
  // non-positive ortho height.
  Camera(const CameraParams& params, int width, int height);

  // The ray through image position (px, py) in pixels, (0, 0) the top-left corner of the image;
  // direction unit length. `origin_shift` is subtracted from the origin (the scene's origin).
  void ray(double px, double py, const Vec3d& origin_shift, Vec3d& origin, Vec3d& direction) const;

  const CameraParams& params() const { return params_; }
  const Vec3d& forward() const { return forward_; }
  const Vec3d& right() const { return right_; }
  const Vec3d& up() const { return up_; }
  bool orthographic() const { return params_.ortho_height.has_value(); }

 private:
  CameraParams params_;
  Vec3d forward_, right_, up_;
  double half_width_ = 0, half_height_ = 0;  // of the image plane at distance 1 (or of the ortho view)
  double inv_width_ = 0, inv_height_ = 0;
};

}  // namespace vicinity
