// Frame: one rendered image and what comes with it: 8-bit sRGB colour, the depth buffer (ray
// distance t along the unit view ray, +inf for background), the edge overlay, optionally linear
// float colour (for OpenEXR) and the particle seen at each pixel, and the frame's timings.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace vicinity {

inline constexpr std::uint32_t kNoParticle = std::numeric_limits<std::uint32_t>::max();
inline constexpr std::size_t kLiveDemandCap = std::size_t{1} << 22;

// A sample that read live textures (textures/LiveTextures.h) not yet final there: its particle
// (BVH primitive) and the footprint its bilinear lookup reads (bilinear::footprint_base at the
// live textures' resolution), what the live bake does next for this view.
struct TexelDemand {
  std::uint32_t primitive, texel;
  bool operator==(const TexelDemand&) const = default;
};

struct FrameTimings {
  double trace_ms = 0;   // primary rays into the G-buffer
  double shade_ms = 0;   // normals, colour, lights, shadow rays, resolve
  double edges_ms = 0;
  double total_ms = 0;
};

struct Frame {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;      // 3 bytes per pixel, sRGB, rows top to bottom
  std::vector<float> depth;           // per pixel: nearest sample's t; +inf where all samples miss
  std::vector<std::uint8_t> edges;    // per pixel edge coverage 0..255; empty when edges are off
  std::vector<float> linear_rgb;      // 3 floats per pixel, when RenderSettings::keep_linear
  std::vector<std::uint32_t> particles;  // scene index seen at the first sample, when keep_particles
  std::vector<std::uint32_t> primitives; // BVH primitive seen at the first sample (kNoParticle: none), when keep_primitives
  // With live textures: the samples that read them, those whose texels were all final, and the
  // footprints of the others (consecutive repeats left out; at most kLiveDemandCap of them, 32 MB,
  // so a huge supersampled frame stays bounded: the next frame asks for the rest).
  std::uint64_t live_samples = 0, live_exact_samples = 0;
  std::vector<TexelDemand> live_demand;
  std::uint64_t primary_rays = 0, shadow_rays = 0;
  FrameTimings timings;
};

}  // namespace vicinity
