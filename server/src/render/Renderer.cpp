#include "render/Renderer.h"

#include "render/CategoricalColors.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "base/Check.h"
#include "base/InputError.h"
#include "render/PrimaryRays.h"
#include "render/Srgb8.h"
#include "render/TileDealer.h"
#include "textures/UvMapping.h"
#include "trace/RayPacket.h"
#include "trace/SphereIntersect.h"

namespace vicinity {

namespace {

constexpr int kTile = 16;  // samples (trace) or pixels (shade) per tile side
constexpr int kLanes = 16;
constexpr float kInf = std::numeric_limits<float>::infinity();

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

double ulp_of(double v) { return std::nextafter(static_cast<float>(std::abs(v)), kInf) - static_cast<float>(std::abs(v)); }

void validate(const RenderSettings& s) {
  if (s.width < 1 || s.height < 1 || s.width > 16384 || s.height > 16384)
    throw InputError("render: the image size must be between 1x1 and 16384x16384");
  if (s.supersample < 1 || s.supersample > 8) throw InputError("render: supersampling must be 1..8");
  if (s.reduce != 1 && s.reduce != 2 && s.reduce != 4) throw InputError("render: reduced resolution must be 1, 2 or 4");
  if (s.edges.enabled && s.edges.kernel != 3 && s.edges.kernel != 5) throw InputError("render: the edge kernel must be 3 or 5");
  if (s.edges.enabled && !(s.edges.threshold >= 0)) throw InputError("render: the edge threshold must be >= 0");
}

// Runs `work` (which deals itself tiles from `dealer`) on as many tasks as the arena has threads,
// four times over so a helper that left can come back once nothing waits; then the calling
// thread renders whatever helpers gave back or never took.
template <typename Work>
void run_dealt(TileDealer& dealer, const RenderStop& stop, const Work& work) {
  const int tasks = 4 * tbb::this_task_arena::max_concurrency();
  tbb::parallel_for(tbb::blocked_range<int>(0, tasks, 1), [&](const tbb::blocked_range<int>&) { work(); },
                    tbb::simple_partitioner());
  if (!dealer.all_done() && !stop.requested()) work();
}

}  // namespace

Vec3d light_direction(const ShadingSettings& shading, const Camera& camera) {
  const Vec3d light = shading.light_direction ? *shading.light_direction
                                              : -0.7 * camera.forward() + 0.55 * camera.up() - 0.45 * camera.right();
  if (!(length(light) > 0) || !is_finite(light)) throw InputError("render: the light direction must be a non-zero vector");
  return normalize(light);
}

void Renderer::throw_if_stopped(const RenderStop& stop) {
  if (!stop.requested()) return;
  sample_depth_.clear();  // half a frame's depth: no overlay may be computed from it
  traced_key_ = {};       // nor a frame shaded from it
  lit_light_.reset();     // nor its shadows
  if (stop.cancel && stop.cancel->load(std::memory_order_relaxed))
    throw RenderStopped(RenderStopped::Reason::cancelled, "render: cancelled");
  char limit[32];
  std::snprintf(limit, sizeof limit, "%.3g", stop.deadline_ms / 1000.0);
  throw RenderStopped(RenderStopped::Reason::deadline, std::string("frame exceeded the ") + limit + " s deadline");
}

Frame Renderer::render(const SphereBvh& bvh, const CameraParams& camera_params, const RenderSettings& settings,
                       const RenderStop& stop) {
  return render_frame(bvh, camera_params, settings, stop, nullptr);
}

Frame Renderer::render(const std::shared_ptr<const SphereBvh>& bvh, const CameraParams& camera_params, const RenderSettings& settings,
                       const RenderStop& stop) {
  VICINITY_CHECK(bvh != nullptr);
  return render_frame(*bvh, camera_params, settings, stop, &bvh);
}

Frame Renderer::render_frame(const SphereBvh& bvh, const CameraParams& camera_params, const RenderSettings& settings,
                             const RenderStop& stop, const std::shared_ptr<const SphereBvh>* shared) {
  validate(settings);
  const auto t_start = Clock::now();
  pixel_width_ = std::max(1, settings.width / settings.reduce);
  pixel_height_ = std::max(1, settings.height / settings.reduce);
  factor_ = settings.supersample;
  sample_width_ = pixel_width_ * factor_;
  sample_height_ = pixel_height_ * factor_;
  seed_ = settings.seed;
  mean_radius_ = bvh.mean_radius() > 0 ? bvh.mean_radius() : 1.0;
  const Camera camera(camera_params, pixel_width_, pixel_height_);
  const std::size_t samples = static_cast<std::size_t>(sample_width_) * sample_height_;

  // The G-buffer holds this frame's trace when the last trace ran to its end from the same BVH
  // object, camera, grid and seed. The same object: the same address under the same owner, still
  // alive (an expired weak_ptr's owner is never a new BVH's; the address tells aliasing pointers
  // of one owner apart, as the catalog's step BVHs are).
  const auto same_bvh = [&] {
    if (!shared) return false;
    const std::shared_ptr<const SphereBvh> last = traced_key_.bvh.lock();
    return last && last.get() == shared->get() && !last.owner_before(*shared) && !shared->owner_before(last);
  };
  const bool reuse = traced_key_.complete && same_bvh() && traced_key_.camera == camera_params &&
                     traced_key_.sample_width == sample_width_ && traced_key_.sample_height == sample_height_ &&
                     traced_key_.factor == factor_ && traced_key_.seed == seed_ && gbuffer_.size() == samples &&
                     sample_depth_.size() == samples;

  Frame frame;
  frame.width = pixel_width_;
  frame.height = pixel_height_;

  auto t0 = Clock::now();
  if (!reuse) {
    traced_key_ = {};  // a stopped trace leaves no key
    lit_light_.reset();
    gbuffer_.resize(samples);
    sample_depth_.resize(samples);
    frame.primary_rays = samples;
    trace(bvh, camera, stop);
    throw_if_stopped(stop);
    frame.timings.trace_ms = ms_since(t0);
    if (shared) traced_key_ = {*shared, camera_params, sample_width_, sample_height_, factor_, seed_, true};
  }

  t0 = Clock::now();
  shade(bvh, camera, settings, stop, frame);
  throw_if_stopped(stop);
  frame.timings.shade_ms = ms_since(t0);

  if (settings.edges.enabled) {
    t0 = Clock::now();
    frame.edges = edges(settings.edges);
    frame.timings.edges_ms = ms_since(t0);
  }
  frame.timings.total_ms = ms_since(t_start);
  return frame;
}

void Renderer::trace(const SphereBvh& bvh, const Camera& camera, const RenderStop& stop) {
  const PrimaryRays rays(camera, bvh, factor_, sample_width_, seed_);
  traced_ = bvh.traced(rays.start_outside_spheres());
  const int tiles_x = (sample_width_ + kTile - 1) / kTile, tiles_y = (sample_height_ + kTile - 1) / kTile;

  TileDealer dealer(tiles_x * tiles_y, stop);
  const auto work = [&] {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 packet{};  // unused lanes too: Debian's Embree asserts on garbage in them
    alignas(64) int valid[kLanes];
    Vec3d origin[kLanes], direction[kLanes];
    double start[kLanes];
    std::size_t index[kLanes];
    dealer.work([&](int tile, auto&& yield) {
      const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
      for (int by = y0; by < y0 + kTile; by += 4)
        for (int bx = x0; bx < x0 + kTile; bx += 4) {
          if (yield()) return false;  // within a block of 16 rays of leaving for another render
          bool any = false;
          for (int lane = 0; lane < kLanes; ++lane) {
            valid[lane] = 0;
            const int sx = bx + lane % 4, sy = by + lane / 4;
            if (sx >= sample_width_ || sy >= sample_height_) continue;
            const std::size_t i = static_cast<std::size_t>(sy) * sample_width_ + sx;
            index[lane] = i;
            gbuffer_[i] = {kInf, kNoParticle, 0, 0, 0, false};
            sample_depth_[i] = kInf;
            if (!rays.ray(sx, sy, origin[lane], direction[lane], start[lane])) continue;  // nothing there to hit
            set_ray(packet.ray, lane, Vec3f(origin[lane]), Vec3f(direction[lane]), kInf);
            packet.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
            valid[lane] = -1;
            any = true;
          }
          if (!any) continue;
          rtcIntersect16(valid, traced_.handle, &context, &packet);
          for (int lane = 0; lane < kLanes; ++lane) {
            if (!valid[lane] || packet.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) continue;
            const std::uint32_t prim = traced_.primitive(packet.hit.primID[lane]);
            const Vec3d c(bvh.centre(prim));
            const double r = bvh.radius(prim);
            const SphereHit h = intersect_sphere(origin[lane], direction[lane], c, r);
            double t;
            Vec3d n;
            bool inside = false;
            if (h.hit) {
              t = h.t;
              n = h.normal;
              inside = h.from_inside;
            } else {  // grazing: Embree's float ray touched, the exact one passes by: a silhouette pixel
              t = packet.ray.tfar[lane];
              const Vec3d offset = origin[lane] + direction[lane] * t - c;
              n = length(offset) > 0 ? normalize(offset) : -direction[lane];
            }
            if (inside) n = -n;  // the inner wall faces the viewer
            Sample& s = gbuffer_[index[lane]];
            s = {static_cast<float>(start[lane] + t), prim, static_cast<float>(n.x), static_cast<float>(n.y),
                 static_cast<float>(n.z), inside};
            sample_depth_[index[lane]] = s.t;
          }
        }
      return true;
    });
  };
  run_dealt(dealer, stop, work);
}

void Renderer::shade(const SphereBvh& bvh, const Camera& camera, const RenderSettings& settings, const RenderStop& stop,
                     Frame& frame) {
  const ShadingSettings& sh = settings.shading;
  const Scene& scene = bvh.scene();
  const Attribute* attribute = nullptr;
  ColorMapping mapping = sh.mapping;
  if (sh.attribute) {
    attribute = scene.find_attribute(*sh.attribute);
    if (!attribute) throw InputError("render: no attribute '" + *sh.attribute + "' to colour by");
    if (attribute->categorical() && mapping.category_srgb.empty()) mapping.category_srgb = categorical_colors_srgb(*attribute);
    if (sh.auto_range) {
      float lo = kInf, hi = -kInf;
      for (float v : attribute->values)
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
      if (lo <= hi) mapping.lo = lo, mapping.hi = hi;  // all NaN: keep the given range, every pixel gets the NaN colour
    }
  }
  if (sh.textures && sh.textures->size() != bvh.size())
    throw InputError("render: the textures hold " + std::to_string(sh.textures->size()) + " particles, the crop has " +
                     std::to_string(bvh.size()));
  if (sh.baked_light && (!sh.textures || !sh.textures->has_light()))
    throw InputError(sh.textures ? "render: baked light was asked for, but the textures have no light channel (bake with --light)"
                                 : "render: baked light was asked for, but no textures are given");
  if (!sh.textures && sh.live_textures && sh.live_textures->size() != bvh.size())
    throw InputError("render: the live textures hold " + std::to_string(sh.live_textures->size()) + " particles, the crop has " +
                     std::to_string(bvh.size()));
  // Fixed for the frame: every pixel sees the live bake's gain as it was when the frame started.
  const std::optional<LiveTextures::Sampler> live_sampler =
      !sh.textures && sh.live_textures ? std::optional(sh.live_textures->sampler()) : std::nullopt;
  const LiveTextures::Sampler* live = live_sampler ? &*live_sampler : nullptr;
  const bool baked_light = sh.baked_light;
  const bool shadow_rays_needed = sh.shadows && !baked_light;  // baked light has its shadows already
  const ColorLut lut(mapping);
  const Vec3f uniform_linear{srgb_to_linear(sh.particle_srgb.x), srgb_to_linear(sh.particle_srgb.y),
                             srgb_to_linear(sh.particle_srgb.z)};
  const Vec3f background{srgb_to_linear(sh.background_srgb.x), srgb_to_linear(sh.background_srgb.y),
                         srgb_to_linear(sh.background_srgb.z)};
  const Vec3f L(light_direction(sh, camera));
  static const Srgb8Encoder encoder;
  const PrimaryRays primary(camera, bvh, factor_, sample_width_, seed_);

  const std::size_t pixels = static_cast<std::size_t>(pixel_width_) * pixel_height_;
  frame.rgb.assign(3 * pixels, 0);
  frame.depth.assign(pixels, kInf);
  if (settings.keep_linear) frame.linear_rgb.assign(3 * pixels, 0.f);
  if (settings.keep_particles) frame.particles.assign(pixels, kNoParticle);
  if (settings.keep_primitives) frame.primitives.assign(pixels, kNoParticle);

  const int k = factor_, per_pixel = k * k;
  const float inv_samples = 1.f / static_cast<float>(per_pixel);
  const int tiles_x = (pixel_width_ + kTile - 1) / kTile, tiles_y = (pixel_height_ + kTile - 1) / kTile;
  // Which samples are lit: the last frame's answer when it traced shadow rays along this light
  // from this G-buffer, else shadow rays answer it now, in packets of 16.
  const bool shadows_known = shadow_rays_needed && lit_light_ && *lit_light_ == L;
  const bool trace_shadows = shadow_rays_needed && !shadows_known;
  if (trace_shadows) {
    lit_light_.reset();  // until this frame's shadow rays are all in
    lit_.resize(gbuffer_.size());
  } else if (!shadow_rays_needed) {
    lit_light_.reset();
    std::vector<std::uint8_t>().swap(lit_);  // no memory for shadows that are off
  }
  std::atomic<std::uint64_t> shadow_rays{0}, live_samples{0}, live_exact{0};
  for (std::vector<TexelDemand>& d : live_demand_) d.clear();
  const std::size_t demand_cap = kLiveDemandCap / static_cast<std::size_t>(std::max(1, tbb::this_task_arena::max_concurrency()));

  TileDealer dealer(tiles_x * tiles_y, stop);
  const auto work = [&] {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    // Value-initialised: a partial packet's unused lanes are masked off, yet Debian's Embree
    // (built with assertions) still aborts on garbage in them (Assertion `all(valid,
    // ray.valid())` in occluded, seen under load with shadows on cut-away crops).
    alignas(64) RTCRay16 shadow{};
    alignas(64) int valid[kLanes];
    std::size_t sample_of_lane[kLanes];
    std::uint64_t rays = 0, live_here = 0, exact_here = 0;
    std::vector<TexelDemand>* const demand = live ? &live_demand_.local() : nullptr;
    dealer.work([&](int tile, auto&& yield) {
      if (yield()) return false;  // before the tile's first ray or count
      const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
      const int x1 = std::min(x0 + kTile, pixel_width_), y1 = std::min(y0 + kTile, pixel_height_);
      const auto sample_index = [&](int x, int y, int s) {
        return static_cast<std::size_t>(y * k + s / k) * sample_width_ + static_cast<std::size_t>(x * k + s % k);
      };
      const auto sample_at = [&](int x, int y, int s) -> const Sample& { return gbuffer_[sample_index(x, y, s)]; };

      // Neighbouring pixels often show particles far apart in memory (files are rarely sorted in
      // space): ask for the tile's attribute values up front, so their cache misses overlap.
      if (attribute)
        for (int y = y0; y < y1; ++y)
          for (int x = x0; x < x1; ++x)
            for (int s = 0; s < per_pixel; ++s)
              if (const Sample& smp = sample_at(x, y, s); smp.primitive != kNoParticle)
                __builtin_prefetch(&attribute->values[bvh.particle(smp.primitive)]);

      // Shadow rays for the tile's samples that face the light, 16 at a time.
      if (trace_shadows) {
        int lanes = 0;
        const auto flush = [&] {
          if (lanes == 0) return;
          for (int lane = lanes; lane < kLanes; ++lane) valid[lane] = 0;
          rtcOccluded16(valid, traced_.handle, &context, &shadow);
          for (int lane = 0; lane < lanes; ++lane) lit_[sample_of_lane[lane]] = shadow.tfar[lane] >= 0.f;
          rays += static_cast<std::uint64_t>(lanes);
          lanes = 0;
        };
        for (int y = y0; y < y1; ++y)
          for (int x = x0; x < x1; ++x)
            for (int s = 0; s < per_pixel; ++s) {
              const std::size_t i = sample_index(x, y, s);
              const Sample& smp = gbuffer_[i];
              lit_[i] = 1;
              if (smp.primitive == kNoParticle || smp.inside) continue;
              const Vec3f n{smp.nx, smp.ny, smp.nz};
              if (dot(n, L) <= 0.f) continue;  // self-shadowed: no ray needed
              // Start on the surface (centre + r n: exact) plus an offset relative to the radius,
              // never less than the float spacing there.
              const Vec3d c(bvh.centre(smp.primitive));
              const double r = bvh.radius(smp.primitive);
              const Vec3d p = c + Vec3d(n) * r;
              const double eps = 1e-3 * r + 4.0 * ulp_of(std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}));
              const Vec3d o = p + Vec3d(n) * eps;
              set_ray(shadow, lanes, Vec3f(o), L, kInf);
              valid[lanes] = -1;
              sample_of_lane[lanes] = i;
              if (++lanes == kLanes) flush();
            }
        flush();
      }

      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
          Vec3f sum{0, 0, 0};
          float nearest = kInf;
          for (int s = 0; s < per_pixel; ++s) {
            const Sample& smp = sample_at(x, y, s);
            if (smp.primitive == kNoParticle) {
              sum += background;
              continue;
            }
            nearest = std::min(nearest, smp.t);
            const std::uint32_t particle = bvh.particle(smp.primitive);
            const Vec3f base = attribute ? lut.lookup(attribute->values[particle]) : uniform_linear;
            const Vec3f n{smp.nx, smp.ny, smp.nz};
            const bool lit_here = !shadow_rays_needed || lit_[sample_index(x, y, s)];
            const float n_dot_l = lit_here ? std::max(0.f, dot(n, L)) : 0.f;
            // Vicinity shading: the ambient term times the baked visibility at this point of the
            // sphere (the outward normal's uv; for the inner wall the normal was flipped).
            float ambient = sh.ambient;
            float direct = n_dot_l;
            if (sh.textures) {
              const Vec3f outward = smp.inside ? -n : n;
              const Uv<float> uv = uv_of_direction(outward);
              ambient *= sh.textures->lookup(smp.primitive, uv.u, uv.v);
              // The inner wall (camera inside a sphere) casts no shadow ray and gets no direct light.
              if (baked_light) direct = smp.inside ? 0.f : sh.textures->lookup_light(smp.primitive, uv.u, uv.v);
            } else if (live) {
              const Uv<float> uv = uv_of_direction(smp.inside ? -n : n);
              std::uint32_t missing = LiveTextures::kExact;
              ambient *= live->lookup(smp.primitive, uv.u, uv.v, &missing);
              ++live_here;
              if (missing == LiveTextures::kExact) ++exact_here;
              else if (const TexelDemand d{smp.primitive, missing};
                       demand->size() < demand_cap && (demand->empty() || demand->back() != d))
                demand->push_back(d);
            }
            Vec3f colour = base * (ambient + sh.diffuse * direct);
            if (sh.phong && n_dot_l > 0.f) {
              double px, py;
              primary.position(x * k + s % k, y * k + s / k, px, py);
              Vec3d o, d;
              camera.ray(px, py, Vec3d(), o, d);
              const Vec3f h = normalize(L - Vec3f(d));
              const float spec = sh.specular * std::pow(std::max(0.f, dot(n, h)), sh.shininess);
              colour += Vec3f(spec, spec, spec);
            }
            sum += colour;
          }
          const std::size_t p = static_cast<std::size_t>(y) * pixel_width_ + x;
          const Vec3f c = sum * inv_samples;
          frame.rgb[3 * p + 0] = encoder.encode(c.x);
          frame.rgb[3 * p + 1] = encoder.encode(c.y);
          frame.rgb[3 * p + 2] = encoder.encode(c.z);
          frame.depth[p] = nearest;
          if (settings.keep_linear) {
            frame.linear_rgb[3 * p + 0] = c.x;
            frame.linear_rgb[3 * p + 1] = c.y;
            frame.linear_rgb[3 * p + 2] = c.z;
          }
          if (settings.keep_particles) {
            const Sample& first = sample_at(x, y, 0);
            frame.particles[p] = first.primitive == kNoParticle ? kNoParticle : bvh.particle(first.primitive);
          }
          if (settings.keep_primitives) frame.primitives[p] = sample_at(x, y, 0).primitive;
        }
      return true;
    });
    shadow_rays += rays;
    live_samples += live_here;
    live_exact += exact_here;
  };
  run_dealt(dealer, stop, work);
  if (trace_shadows && !stop.requested()) lit_light_ = L;  // a stopped frame's bits are half done
  frame.shadow_rays = shadow_rays.load();
  frame.live_samples = live_samples.load();
  frame.live_exact_samples = live_exact.load();
  frame.live_demand.clear();
  if (live)
    for (const std::vector<TexelDemand>& d : live_demand_) frame.live_demand.insert(frame.live_demand.end(), d.begin(), d.end());
}

std::vector<std::uint8_t> Renderer::edges(const EdgeSettings& settings) const {
  const std::size_t pixels = static_cast<std::size_t>(pixel_width_) * pixel_height_;
  std::vector<std::uint8_t> mask(pixels, 0);
  if (sample_depth_.empty()) return mask;
  const float threshold = static_cast<float>(settings.threshold * mean_radius_);
  if (factor_ == 1) {
    detect_edges(sample_depth_, sample_width_, sample_height_, threshold, settings.graded, settings.kernel, mask);
  } else {
    std::vector<std::uint8_t> fine(sample_depth_.size());
    detect_edges(sample_depth_, sample_width_, sample_height_, threshold, settings.graded, settings.kernel, fine);
    downsample_mask(fine, pixel_width_, pixel_height_, factor_, mask);
  }
  return mask;
}

}  // namespace vicinity
