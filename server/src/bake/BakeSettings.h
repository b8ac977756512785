// What a bake computes (plain data; the CLI and, later, the REST job parameters fill one).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "math/Vec3.h"

namespace vicinity {

// The luminance a ray that escapes adds, by its direction.
struct Background {
  bool sky = false;
  float uniform = 1.f;                 // uniform background
  Vec3d up{0, 0, 1};                   // sky: gradient from `bottom` (looking down) to `top` (up)
  float top = 1.f, bottom = 0.2f;
  float luminance(const Vec3d& direction) const {
    if (!sky) return uniform;
    const double t = 0.5 * (1.0 + dot(direction, up));
    return static_cast<float>(bottom + (top - bottom) * t);
  }
  std::string describe() const;  // stored in the texture file
};

// How texels inside other particles are found (they trace nothing that counts, and are dilated).
enum class InsideTest {
  exact,       // the texel's centre is inside another sphere (point query on a grid)
  back_faces,  // the 2004 method: enough of the texel's rays hit a back face (closest-hit rays,
               // no neighbour culling; slower, and wrong where a ray leaves through a third sphere)
  off,         // none: texels inside other particles bake dark
};

// Optional baked direct light (the 2004 method's second term): a directional light whose
// shadowed Lambert term is baked per texel, kept apart from the ambient occlusion.
struct BakedLight {
  Vec3d direction{0, 0, 1};  // towards the light, world frame; normalised on use
  float intensity = 1.f;
};

struct BakeSettings {
  int resolution = 16;      // texels per side
  int samples = 49;         // rays per texel: a 7x7 jittered pattern when a square, random otherwise
  std::uint64_t seed = 0;   // per particle the random stream is (seed, particle id)
  Background background;
  float gamma = 2.f;        // stored with the textures, applied when they are loaded for rendering
  std::optional<float> max_distance;  // rays stop after this many radii (speed/quality knob)
  InsideTest inside_test = InsideTest::exact;
  float back_face_fraction = 0.5f;    // back_faces: inside when at least this fraction of rays hit one
  // Test each ray against the particle's near neighbours first and trace only those that pass
  // them; exact for any-hit occlusion up to float rounding at grazing rays.
  bool neighbour_culling = true;
  float neighbour_reach = 2.f;        // neighbours whose surface is within this many radii (2: fastest measured)
  bool verify_culling = false;        // also trace culled rays with Embree and count disagreements
  // Leave out hidden particles: first trace this many rays per outside texel (0: off); when not
  // one escapes, the particle is hidden and all its texels get 0 instead of the full bake.
  int hidden_probe = 0;
  // Adaptive sampling (0: off): trace a texel in batches of 16 after `adaptive_min` rays and stop
  // once the standard error of its mean is below this, up to `samples` rays.
  float adaptive_tolerance = 0.f;
  int adaptive_min = 16;
  // Baked direct light: per texel the mean over its S sample points of
  // intensity * max(0, n.l) * (one unbounded shadow ray towards l escapes). None: AO only.
  std::optional<BakedLight> light;
  std::string validate() const;       // empty when fine, else what is wrong (naming the field)
};

}  // namespace vicinity
