// What a frame looks like: size, sampling, shading and edges. Plain data; the CLI and (later)
// each server session fill one.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "edges/Edges.h"
#include "math/Vec3.h"
#include "render/ColorMap.h"
#include "textures/LiveTextures.h"
#include "textures/TextureSet.h"

namespace vicinity {

struct ShadingSettings {
  std::optional<std::string> attribute;    // colour by this attribute; none: one colour
  ColorMapping mapping;                    // map, range, log scale, NaN and out-of-range colours
  bool auto_range = true;                  // range from the attribute's finite min/max (whole scene)
  Vec3f particle_srgb{0.72f, 0.76f, 0.86f};  // the one colour when no attribute is chosen
  std::optional<Vec3d> light_direction;    // towards the light, world frame; none: from the camera's upper left
  float ambient = 0.3f;                    // times the baked vicinity shading when `textures` is set
  const TextureSet* textures = nullptr;    // baked for the same scene and crop (rows = BVH primitives)
  // Or, while the crop's live bake runs: its textures so far (used only without `textures`).
  const LiveTextures* live_textures = nullptr;
  float diffuse = 0.7f;
  bool phong = false;
  float specular = 0.35f, shininess = 40.f;
  bool shadows = false;
  // The direct term from the textures' baked light (diffuse x lookup_light(), its shadows baked
  // in) instead of Lambert with render-time shadow rays: no shadow ray is traced, `shadows` is
  // ignored, and Phong highlights (unshadowed) still use light_direction. Needs textures with a
  // light channel (InputError otherwise).
  bool baked_light = false;
  Vec3f background_srgb{1.f, 1.f, 1.f};
};

struct RenderSettings {
  int width = 1280, height = 720;
  int supersample = 1;     // k: k x k jittered samples per pixel (still frames)
  int reduce = 1;          // 1, 2 or 4: render at width/reduce x height/reduce (interaction)
  std::uint64_t seed = 0;  // jitter; the image depends on it, never on the thread count
  ShadingSettings shading;
  EdgeSettings edges;
  bool keep_linear = false;     // fill Frame::linear_rgb
  bool keep_particles = false;  // fill Frame::particles
  bool keep_primitives = false; // fill Frame::primitives (the live bake's view hints)
};

}  // namespace vicinity
