// The numerically robust ray/sphere intersection of Haines, Guenther and Akenine-Moeller,
// "Precision Improvements for Ray/Sphere Intersection" (Ray Tracing Gems, 2019, ch. 7), in
// double precision. Embree finds *which* sphere a ray hits; this recomputes *where*, because the
// hit point and normal derived from Embree's float t lose all precision when t is large against
// the radius (a far camera, a tiny sphere).
#pragma once

#include <cmath>

#include "math/Vec3.h"

namespace vicinity {

struct SphereHit {
  bool hit = false;
  bool from_inside = false;  // the ray started inside the sphere: t is the exit
  double t = 0;              // along the (unit) direction
  Vec3d normal;              // unit outward normal at the hit point
  Vec3d offset;              // hit point minus centre, without cancellation (|offset| = r)
};

// `direction` must be unit length. Rays that start inside hit the far side (from_inside).
// Only hits with t >= t_min count.
inline SphereHit intersect_sphere(const Vec3d& origin, const Vec3d& direction, const Vec3d& centre, double radius,
                                  double t_min = 0.0) {
  const Vec3d f = origin - centre;
  const double b = -dot(f, direction);          // t of the point closest to the centre
  const Vec3d perp = f + direction * b;         // from the centre to that point
  const double disc = radius * radius - dot(perp, perp);  // r^2 - |f - (f.d)d|^2: no b^2 - c cancellation
  SphereHit out;
  if (disc < 0.0) return out;
  const double half_chord = std::sqrt(disc);
  // Near root q/1 and far root c/q avoid subtracting nearly equal numbers.
  const double c = dot(f, f) - radius * radius;
  const double q = b + std::copysign(half_chord, b);
  double t0 = c / q, t1 = q;
  if (q == 0.0) t0 = t1 = 0.0;  // origin on the surface, ray tangent
  if (t0 > t1) std::swap(t0, t1);
  double t;
  if (t0 >= t_min) t = t0;
  else if (t1 >= t_min) t = t1, out.from_inside = true;
  else return out;
  out.hit = true;
  out.t = t;
  // o + t d - c = perp + (t - b) d, and t - b is -half_chord (near root) or +half_chord (far
  // root): exact, where o + t d - c cancels catastrophically for t >> r.
  out.offset = perp + direction * (out.from_inside ? half_chord : -half_chord);
  const double len = length(out.offset);
  out.normal = len > 0.0 ? out.offset / len : -direction;
  return out;
}

}  // namespace vicinity
