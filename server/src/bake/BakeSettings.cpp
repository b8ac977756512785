#include "bake/BakeSettings.h"

#include <cmath>
#include <cstdio>

namespace vicinity {

std::string Background::describe() const {
  char buf[160];
  if (!sky) std::snprintf(buf, sizeof buf, "uniform %.9g", static_cast<double>(uniform));
  else
    std::snprintf(buf, sizeof buf, "sky up=%.9g,%.9g,%.9g top=%.9g bottom=%.9g", up.x, up.y, up.z, static_cast<double>(top),
                  static_cast<double>(bottom));
  return buf;
}

std::string BakeSettings::validate() const {
  if (resolution < 1 || resolution > 64) return "resolution must be 1..64 (texels per side), got " + std::to_string(resolution);
  if (samples < 1 || samples > 65536) return "samples must be 1..65536 per texel, got " + std::to_string(samples);
  if (!(gamma > 0.f) || !std::isfinite(gamma)) return "gamma must be a positive number";
  if (max_distance && !(*max_distance > 0.f)) return "max distance must be a positive number of radii";
  if (hidden_probe < 0 || hidden_probe > 64) return "hidden-particle probe must be 0..64 rays per texel";
  if (!(adaptive_tolerance >= 0.f) || !std::isfinite(adaptive_tolerance)) return "adaptive tolerance must be a non-negative number";
  if (adaptive_tolerance > 0.f && (adaptive_min < 2 || adaptive_min > samples))
    return "adaptive minimum must be between 2 and the samples per texel";
  if (inside_test == InsideTest::back_faces && !(back_face_fraction > 0.f && back_face_fraction <= 1.f))
    return "the back-face fraction must be in (0, 1]";
  if (inside_test == InsideTest::back_faces && adaptive_tolerance > 0.f)
    return "adaptive sampling needs the exact inside test (the back-face test counts every ray of a texel)";
  if (!background.sky && !(background.uniform >= 0.f && std::isfinite(background.uniform)))
    return "the background luminance must be a non-negative number";
  if (background.sky && (!(background.top >= 0.f) || !(background.bottom >= 0.f) || !std::isfinite(background.top) ||
                         !std::isfinite(background.bottom)))
    return "the sky's top and bottom luminance must be non-negative numbers";
  if (background.sky && !(length(background.up) > 0) ) return "the sky's up direction must be a non-zero vector";
  if (light && (!is_finite(light->direction) || !(length(light->direction) > 0) || !std::isfinite(length(light->direction))))
    return "light direction must be a finite, non-zero vector";
  if (light && !(light->intensity >= 0.f && std::isfinite(light->intensity)))
    return "light intensity must be a non-negative number";
  return {};
}

}  // namespace vicinity
