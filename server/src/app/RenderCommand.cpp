// vicinity render SCENE -o out.png|out.exr: one frame from the command line, with the camera,
// shading, crop and edge options the server's sessions will have. PNG gets the edge overlay
// composited; EXR holds linear R, G, B (edges composited too), Z (the depth buffer) and, with
// edges on, the overlay's coverage as channel "edge".
#include <tbb/task_arena.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "app/Args.h"
#include "app/Commands.h"
#include "app/CropArgs.h"
#include "app/LoadArgs.h"
#include "textures/LoadTextures.h"
#include "base/InputError.h"
#include "imageio/ImageIO.h"
#include "render/FrameExr.h"
#include "render/Renderer.h"
#include "scene/Fields.h"
#include "scene/Loader.h"
#include "scene/OverlapCheck.h"

namespace vicinity {

namespace {

std::vector<OptionSpec> render_options() {
  std::vector<OptionSpec> specs = load_option_specs();
  specs.push_back(step_option_spec());
  specs.insert(specs.end(), crop_option_specs().begin(), crop_option_specs().end());
  const std::vector<OptionSpec> own = {
      {"textures", true, "baked vicinity shading (.exr from vicinity bake) for the ambient term"},
      {"texture-tolerance", true, "STEPS: keep a texture at 1x1 or 4x4 when its lookups stay within this many 8-bit steps (default 1; 0 exact, -1 off)"},
      {"texture-storage", true, "full|compact|codebook: keep a full-resolution texture as baked (default); or at half resolution, its 2x2 box filter (8x8 for 16x16: a quarter of the memory; smooths the bake's noise, blurs sharp contacts); or as a codeword of a per-scene codebook where it fits one within the bake's noise, else at 4x4 where that fits the 8x8 level, else compact (at most 64 bytes a visible particle, as close to the converged AO as the baked texels; a lattice's in a tenth of the memory; the first load runs a k-means)"},
      {"texture-cache", true, "on|off: keep the loaded 8-bit textures beside the file (.NAME.tT[.c|.cb].vicinity-texset) and read them from there next time (default on)"},
      {"o", true, "output image, .png or .exr (required)"},
      {"size", true, "WxH in pixels (default 1280x720)"},
      {"eye", true, "camera position X,Y,Z (default: a view of the crop, see --frame)"},
      {"look-at", true, "point the camera looks at (default: the framed bounds' centre)"},
      {"up", true, "camera up vector (default: the --up-axis)"},
      {"up-axis", true, "x, y, z, -x, -y or -z: the scene's up for the default view (default z)"},
      {"frame", true, "crop (default) or scene: what the default camera frames"},
      {"fov", true, "vertical field of view in degrees (default 40)"},
      {"ortho", true, "orthographic camera with this view height, instead of a pinhole"},
      {"threads", true, "worker threads (default: all cores)"},
      {"attribute", true, "colour by this attribute"},
      {"colormap", true, "viridis (default), magma, inferno, plasma, cividis, coolwarm, grey"},
      {"range", true, "LO,HI of the colour map (default: the attribute's finite range)"},
      {"log", false, "logarithmic colour scale"},
      {"nan-colour", true, "R,G,B in [0,1] for NaN values (default magenta)"},
      {"below-colour", true, "R,G,B for values below the range (default: the map's first colour)"},
      {"above-colour", true, "R,G,B for values above the range (default: the map's last colour)"},
      {"colour", true, "R,G,B of every particle when no attribute is chosen"},
      {"light", true, "direction towards the light X,Y,Z (default: from the camera's upper left)"},
      {"phong", false, "add a Phong highlight"},
      {"shadows", false, "hard shadows from the light"},
      {"baked-light", false, "direct light from the textures' baked light channel (bake --light) instead of Lambert with shadow "
                             "rays; needs --textures; --light still aims the Phong highlight"},
      {"ambient", true, "ambient term (default 0.3)"},
      {"background", true, "R,G,B background (default 1,1,1)"},
      {"supersample", true, "K: KxK jittered samples per pixel (default 1)"},
      {"reduce", true, "render at 1/2 or 1/4 resolution (2 or 4)"},
      {"seed", true, "jitter seed (default 0)"},
      {"edges", false, "silhouette edges"},
      {"edge-threshold", true, "depth discontinuity for an edge, in mean particle radii (default 1)"},
      {"edge-graded", false, "edge intensity grows with the discontinuity"},
      {"edge-kernel", true, "3 (default) or 5"},
  };
  specs.insert(specs.end(), own.begin(), own.end());
  return specs;
}

Vec3f colour_arg(const Args& args, const char* name, Vec3f fallback) {
  const auto v = args.vector(name);
  if (!v) return fallback;
  if (v->x < 0 || v->x > 1 || v->y < 0 || v->y > 1 || v->z < 0 || v->z > 1)
    throw UsageError(std::string("--") + name + " takes R,G,B values in [0, 1]");
  return Vec3f(*v);
}

RenderSettings settings_from(const Args& args) {
  RenderSettings s;
  if (const auto size = args.value("size")) {
    const std::size_t x = size->find('x');
    std::int64_t w = 0, h = 0;
    if (x == std::string::npos || !parse_integer(size->substr(0, x), w) || !parse_integer(size->substr(x + 1), h))
      throw UsageError("--size needs WxH, e.g. 1280x720, got '" + *size + "'");
    s.width = static_cast<int>(std::clamp<std::int64_t>(w, -1, 1 << 20));
    s.height = static_cast<int>(std::clamp<std::int64_t>(h, -1, 1 << 20));
  }
  if (const auto k = args.integer("supersample")) s.supersample = static_cast<int>(std::clamp<std::int64_t>(*k, -1, 99));
  if (const auto r = args.integer("reduce")) s.reduce = static_cast<int>(std::clamp<std::int64_t>(*r, -1, 99));
  if (const auto seed = args.integer("seed")) s.seed = static_cast<std::uint64_t>(*seed);
  ShadingSettings& sh = s.shading;
  sh.attribute = args.value("attribute");
  if (const auto name = args.value("colormap")) {
    const auto kind = colormap_from_name(*name);
    if (!kind) throw UsageError("unknown --colormap '" + *name + "'; choose one of " + std::string(kColorMapNames));
    sh.mapping.kind = *kind;
  }
  if (const auto range = args.value("range")) {
    const auto v = numbers_arg("range", *range, 2);
    sh.mapping.lo = static_cast<float>(v[0]);
    sh.mapping.hi = static_cast<float>(v[1]);
    sh.auto_range = false;
  }
  sh.mapping.log_scale = args.flag("log");
  sh.mapping.nan_srgb = colour_arg(args, "nan-colour", sh.mapping.nan_srgb);
  if (args.value("below-colour")) sh.mapping.below_srgb = colour_arg(args, "below-colour", {});
  if (args.value("above-colour")) sh.mapping.above_srgb = colour_arg(args, "above-colour", {});
  sh.particle_srgb = colour_arg(args, "colour", sh.particle_srgb);
  sh.light_direction = args.vector("light");
  sh.phong = args.flag("phong");
  sh.shadows = args.flag("shadows");
  sh.baked_light = args.flag("baked-light");
  if (const auto a = args.number("ambient")) sh.ambient = static_cast<float>(*a);
  sh.background_srgb = colour_arg(args, "background", sh.background_srgb);
  s.edges.enabled = args.flag("edges");
  s.edges.threshold = 1.0f;
  if (const auto t = args.number("edge-threshold")) s.edges.threshold = static_cast<float>(*t);
  s.edges.graded = args.flag("edge-graded");
  if (const auto k = args.integer("edge-kernel")) s.edges.kernel = static_cast<int>(std::clamp<std::int64_t>(*k, -1, 99));
  return s;
}

// The default view frames the crop (what is rendered), unless --frame scene asks for the whole.
CameraParams camera_from(const Args& args, const Scene& scene, const CropSelection& selection, const RenderSettings& s) {
  const double aspect = static_cast<double>(s.width) / std::max(1, s.height);
  const std::string frame = args.value("frame").value_or("crop");
  if (frame != "crop" && frame != "scene") throw UsageError("--frame must be crop or scene, got '" + frame + "'");
  Vec3d up_axis{0, 0, 1};
  if (const auto name = args.value("up-axis")) {
    const auto axis = up_axis_from_name(*name);
    if (!axis) throw UsageError("--up-axis must be x, y, z, -x, -y or -z, got '" + *name + "'");
    up_axis = *axis;
  }
  const Bounds3d framed = frame == "scene" ? scene.bounds() : selection_bounds(scene, selection);
  CameraParams c = CameraParams::framing(framed, aspect, args.number("fov").value_or(40.0), up_axis);
  const auto eye = args.vector("eye");
  const auto look_at = args.vector("look-at");
  if (look_at) c.look_at = *look_at;
  if (eye) c.eye = *eye;
  else if (look_at) c.eye = *look_at + (c.eye - framed.centre());  // keep the framing distance
  if (const auto up = args.vector("up")) c.up = *up;
  if (const auto ortho = args.number("ortho")) c.ortho_height = *ortho;
  return c;
}

// Edge coverage over the colour: the overlay a client composites, done here for still images.
void composite_edges(Frame& frame) {
  if (frame.edges.empty()) return;
  for (std::size_t p = 0; p < frame.edges.size(); ++p) {
    const int keep = 255 - frame.edges[p];
    for (int c = 0; c < 3; ++c) {
      std::uint8_t& v = frame.rgb[3 * p + static_cast<std::size_t>(c)];
      v = static_cast<std::uint8_t>((v * keep + 127) / 255);
      if (!frame.linear_rgb.empty()) frame.linear_rgb[3 * p + static_cast<std::size_t>(c)] *= static_cast<float>(keep) / 255.f;
    }
  }
}

void write_image(const std::string& path, const Frame& frame) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".png") return write_png(path, frame.width, frame.height, frame.rgb);
  write_frame_exr(path, frame);
}

}  // namespace

int run_render(int argc, char** argv) {
  const std::vector<OptionSpec> specs = render_options();
  const Args args("render", specs, argc, argv, 2);
  if (args.positionals().size() != 1) throw UsageError("usage: vicinity render SCENE -o out.png|out.exr [options]\n" + Args::help_text(specs));
  const auto out = args.value("o");
  const std::string ext = out ? std::filesystem::path(*out).extension().string() : "";
  if (!out || (ext != ".png" && ext != ".exr")) throw UsageError("vicinity render needs -o FILE.png or -o FILE.exr");
  RenderSettings settings = settings_from(args);
  settings.keep_linear = ext == ".exr";
  if (settings.shading.baked_light && !args.value("textures")) throw UsageError("--baked-light needs --textures FILE.exr");
  const Crop crop = crop_from(args);
  const int threads = static_cast<int>(args.integer("threads").value_or(std::int64_t{tbb::task_arena::automatic}));
  if (threads != tbb::task_arena::automatic && (threads < 1 || threads > 4096)) throw UsageError("--threads must be 1..4096");
  const std::int64_t texture_tolerance = args.integer("texture-tolerance").value_or(kDefaultTextureTolerance);
  if (texture_tolerance < -1 || texture_tolerance > 255) throw UsageError("--texture-tolerance must be -1..255 (8-bit steps)");
  const std::string texture_cache = args.value("texture-cache").value_or("on");
  if (texture_cache != "on" && texture_cache != "off") throw UsageError("--texture-cache must be on or off, got '" + texture_cache + "'");
  const TextureStorage texture_storage = texture_storage_from(args);

  const auto t0 = std::chrono::steady_clock::now();
  const Scene scene = load_input_scene(args.positionals()[0], args);
  const double load_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  CropSelection selection = select(scene, crop);
  const CameraParams camera = camera_from(args, scene, selection, settings);
  EmbreeDevice device;
  tbb::task_arena arena(threads);
  Frame frame;
  double build_ms = 0;
  std::size_t selected = 0, hidden = 0;
  TextureSet textures;
  arena.execute([&] {
    // Where the radius looks wrong, spheres buried in others are left out of what rays trace.
    const SphereBvh bvh(device, scene, std::move(selection), hidden_surfaces_for(estimate_overlaps(scene)));
    build_ms = bvh.stats().build_ms;
    selected = bvh.size();
    hidden = bvh.stats().hidden;
    if (const auto path = args.value("textures")) {
      textures = load_textures_for(*path, scene, crop, bvh.size(), static_cast<int>(texture_tolerance), texture_storage,
                                   texture_cache == "on" ? TextureCaching::kOn : TextureCaching::kOff);
      settings.shading.textures = &textures;
      if (settings.shading.baked_light && !textures.has_light())
        throw InputError(*path + ": --baked-light needs textures baked with --light, this file has no light channel");
    }
    Renderer renderer;
    frame = renderer.render(bvh, camera, settings);
  });
  composite_edges(frame);
  write_image(*out, frame);
  const FrameTimings& t = frame.timings;
  if (hidden > 0) std::printf("%zu spheres lie inside others: left out of the traced surface\n", hidden);
  std::printf("%dx%d, %zu of %zu particles: load %.1f ms, BVH %.1f ms, trace %.1f ms, shade %.1f ms, edges %.1f ms -> %s\n",
              frame.width, frame.height, selected, scene.size(), load_ms, build_ms, t.trace_ms, t.shade_ms, t.edges_ms,
              out->c_str());
  return 0;
}

}  // namespace vicinity
