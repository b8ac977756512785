// bench_render: 1280x720 frames of the two scenes (1M random spheres, the ~955k
// fireball), each configuration on 1 and 2 threads, next to the raw Embree rate for the very same
// rays measured in the same run: the primary rays from PrimaryRays in the renderer's packets of
// 16, and for shadows the same occlusion rays from the same hit points. The ratio raw time /
// render time is what we optimise (target >= 0.7). Prints Markdown rows for docs/BENCHMARKS.md.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "render/PrimaryRays.h"
#include "render/Renderer.h"
#include "scene/Generators.h"
#include "trace/RayPacket.h"

namespace vicinity {
namespace {

Scene generated(GeneratorKind kind, std::uint64_t n) {
  GeneratorParams p;
  p.count = n;
  return generate(kind, p);
}

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
constexpr float kInf = std::numeric_limits<float>::infinity();

struct RawHit {
  std::uint32_t prim = RTC_INVALID_GEOMETRY_ID;
  float t = kInf;
  Vec3f origin, direction;
};

// The renderer's primary rays, traced with nothing but Embree: same tiles, same packets.
double raw_primary(const SphereBvh& bvh, const Camera& camera, int sw, int sh, int factor, std::vector<RawHit>& hits) {
  const PrimaryRays rays(camera, bvh, factor, sw, 0);
  hits.assign(static_cast<std::size_t>(sw) * sh, {});
  const int tiles_x = (sw + 15) / 16, tiles_y = (sh + 15) / 16;
  const auto t0 = Clock::now();
  tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y), [&](const tbb::blocked_range<int>& range) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 packet;
    alignas(64) int valid[16];
    std::size_t index[16];
    for (int tile = range.begin(); tile != range.end(); ++tile) {
      const int x0 = (tile % tiles_x) * 16, y0 = (tile / tiles_x) * 16;
      for (int by = y0; by < y0 + 16; by += 4)
        for (int bx = x0; bx < x0 + 16; bx += 4) {
          bool any = false;
          for (int lane = 0; lane < 16; ++lane) {
            valid[lane] = 0;
            const int sx = bx + lane % 4, sy = by + lane / 4;
            if (sx >= sw || sy >= sh) continue;
            Vec3d o, d;
            double start;
            if (!rays.ray(sx, sy, o, d, start)) continue;
            index[lane] = static_cast<std::size_t>(sy) * sw + sx;
            set_ray(packet.ray, lane, Vec3f(o), Vec3f(d), kInf);
            packet.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
            valid[lane] = -1;
            any = true;
          }
          if (!any) continue;
          rtcIntersect16(valid, bvh.handle(), &context, &packet);
          for (int lane = 0; lane < 16; ++lane)
            if (valid[lane] && packet.hit.geomID[lane] != RTC_INVALID_GEOMETRY_ID)
              hits[index[lane]] = {packet.hit.primID[lane], packet.ray.tfar[lane],
                                   {packet.ray.org_x[lane], packet.ray.org_y[lane], packet.ray.org_z[lane]},
                                   {packet.ray.dir_x[lane], packet.ray.dir_y[lane], packet.ray.dir_z[lane]}};
        }
    }
  });
  return ms_since(t0);
}

// The renderer's shadow rays (same origins, same light), 16 per packet, nothing else.
double raw_shadows(const SphereBvh& bvh, const std::vector<RawHit>& hits, Vec3f light, std::uint64_t& count) {
  std::atomic<std::uint64_t> total{0};
  const auto t0 = Clock::now();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, hits.size(), 4096), [&](const tbb::blocked_range<std::size_t>& range) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    alignas(64) RTCRay16 ray;
    alignas(64) int valid[16];
    int lanes = 0;
    std::uint64_t n = 0;
    const auto flush = [&] {
      for (int l = lanes; l < 16; ++l) valid[l] = 0;
      if (lanes) rtcOccluded16(valid, bvh.handle(), &context, &ray);
      n += static_cast<std::uint64_t>(lanes);
      lanes = 0;
    };
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const RawHit& h = hits[i];
      if (h.prim == RTC_INVALID_GEOMETRY_ID) continue;
      const Vec3f c = bvh.centre(h.prim);
      const float r = bvh.radius(h.prim);
      const Vec3f n3 = normalize(h.origin + h.direction * h.t - c);
      if (dot(n3, light) <= 0.f) continue;
      const Vec3f o = c + n3 * (r * 1.001f);
      set_ray(ray, lanes, o, light, kInf);
      valid[lanes] = -1;
      if (++lanes == 16) flush();
    }
    flush();
    total += n;
  });
  count = total.load();
  return ms_since(t0);
}

struct Config {
  const char* name;
  bool shadows, edges;
  int supersample;
};

template <typename F>
double best_of(int repeat, F&& f) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < repeat; ++i) best = std::min(best, f());
  return best;
}

// Renders once to warm up, then `repeat` times; the fastest frame's timings, and the last frame.
FrameTimings fastest_frame(int repeat, const SphereBvh& bvh, const CameraParams& params, const RenderSettings& s, Frame& frame) {
  Renderer renderer;
  frame = renderer.render(bvh, params, s);
  FrameTimings best{1e30, 1e30, 1e30, 1e30};
  for (int r = 0; r < repeat; ++r) {
    frame = renderer.render(bvh, params, s);
    if (frame.timings.total_ms < best.total_ms) best = frame.timings;
  }
  return best;
}

void bench_scene(const char* label, const Scene& scene, int width, int height, int repeat) {
  EmbreeDevice device;
  std::printf("\n### %s: %zu spheres, %dx%d\n\n", label, scene.size(), width, height);
  std::printf("| threads | frame | render ms (trace / shade / edges) | rays | render Mrays/s | raw Embree ms | raw Mrays/s | raw / render |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (int threads : {1, 2}) {
    tbb::task_arena arena(threads);
    arena.execute([&] {
      const SphereBvh bvh(device, scene, select(scene, {}));
      std::fprintf(stderr, "%s, %d thread(s): BVH build %.1f ms, %.1f bytes/sphere (BVH) + %.1f (sphere buffer)\n", label,
                   threads, bvh.stats().build_ms, static_cast<double>(bvh.stats().bvh_bytes) / scene.size(),
                   static_cast<double>(bvh.stats().buffer_bytes) / scene.size());
      std::printf("| %d | BVH build | %.1f ms; %.1f B/sphere BVH + %.1f B/sphere buffer | | | | | |\n", threads,
                  bvh.stats().build_ms, static_cast<double>(bvh.stats().bvh_bytes) / scene.size(),
                  static_cast<double>(bvh.stats().buffer_bytes) / scene.size());
      const CameraParams params = CameraParams::framing(scene.bounds(), static_cast<double>(width) / height);
      for (const Config& config : {Config{"primary", false, false, 1}, Config{"+ shadows", true, false, 1},
                                   Config{"+ edges", false, true, 1}, Config{"2x2 supersampled", false, false, 2}}) {
        RenderSettings s;
        s.width = width;
        s.height = height;
        s.supersample = config.supersample;
        s.shading.attribute = scene.attributes().front().name;
        s.shading.shadows = config.shadows;
        s.edges.enabled = config.edges;
        Frame frame;
        const FrameTimings best = fastest_frame(repeat, bvh, params, s, frame);
        const Camera camera(params, width, height);
        std::vector<RawHit> hits;
        const int sw = width * config.supersample, sh = height * config.supersample;
        raw_primary(bvh, camera, sw, sh, config.supersample, hits);  // warm-up
        std::uint64_t shadow_rays = 0;
        const double raw_ms = best_of(repeat, [&] {
          double ms = raw_primary(bvh, camera, sw, sh, config.supersample, hits);
          if (config.shadows) ms += raw_shadows(bvh, hits, Vec3f(light_direction(s.shading, camera)), shadow_rays);
          return ms;
        });
        const double rays = static_cast<double>(frame.primary_rays + frame.shadow_rays);
        const double traced_ms = best.trace_ms + best.shade_ms;  // edges are reported on their own
        std::printf("| %d | %s | %.1f (%.1f / %.1f / %.2f) | %.2fM | %.2f | %.1f | %.2f | %.2f |\n", threads, config.name,
                    best.total_ms, best.trace_ms, best.shade_ms, best.edges_ms, rays / 1e6, rays / traced_ms / 1e3, raw_ms,
                    static_cast<double>(frame.primary_rays + shadow_rays) / raw_ms / 1e3, raw_ms / traced_ms);
        std::fflush(stdout);
      }
    });
  }
}

// Render-time shadows against baked direct light (bench_render --baked-light N): the N-particle
// fireball at width x height on 2 threads, ambient from textures both times. The textures are
// synthetic (constant AO and light planes at 16x16): what a frame costs does not depend on the
// values looked up, and this binary does not link the baker (bench_bake times the bake itself).
void bench_baked_light(std::uint64_t n, int width, int height, int repeat) {
  const Scene scene = generated(GeneratorKind::Fireball, n);
  EmbreeDevice device;
  tbb::task_arena arena(2);
  arena.execute([&] {
    const SphereBvh bvh(device, scene, select(scene, {}));
    const std::size_t texels = 256;
    std::vector<float> ao(bvh.size() * texels, 0.6f), light(bvh.size() * texels);
    for (std::size_t k = 0; k < light.size(); ++k) light[k] = static_cast<float>(k % texels) / texels;  // not constant
    TextureSet::Builder builder(16, bvh.size(), 2.f, 1.f, 1);
    builder.enable_light(1.f);
    builder.add_rows(ao, light);
    const TextureSet textures = std::move(builder).finish();
    const CameraParams params = CameraParams::framing(scene.bounds(), static_cast<double>(width) / height);
    std::printf("| fireball %zu, %dx%d, 2 threads | total ms (best of %d) | shade ms | shadow rays |\n|---|---|---|---|\n", bvh.size(),
                width, height, repeat);
    for (const bool baked : {false, true}) {
      RenderSettings s;
      s.width = width, s.height = height;
      s.shading.textures = &textures;
      s.shading.shadows = true;
      s.shading.baked_light = baked;
      Frame frame;
      const FrameTimings best = fastest_frame(repeat, bvh, params, s, frame);
      std::printf("| %s | %.1f | %.1f | %llu |\n", baked ? "baked light (--baked-light)" : "render-time shadows (--shadows)", best.total_ms,
                  best.shade_ms, static_cast<unsigned long long>(frame.shadow_rays));
    }
  });
}

// A resting view shaded again (bench_render --reshade N), as a session's live-AO refreshes and
// shading changes are: the N-particle fireball at width x height on 2 threads, shadows on, every
// frame reusing the G-buffer (no primary ray). Under the same light the shadow rays' answers are
// kept too; alternating between two lights traces them every frame, which is what every such
// frame cost before they were kept. Without shadows for reference. Median of `repeat` frames.
void bench_reshade(std::uint64_t n, int width, int height, int repeat) {
  const Scene scene = generated(GeneratorKind::Fireball, n);
  EmbreeDevice device;
  tbb::task_arena arena(2);
  arena.execute([&] {
    const auto bvh = std::make_shared<const SphereBvh>(device, scene, select(scene, {}));
    const CameraParams params = CameraParams::framing(scene.bounds(), static_cast<double>(width) / height);
    std::printf("| fireball %zu, %dx%d, 2 threads, G-buffer reused | shade ms (median of %d) | shadow rays a frame |\n|---|---|---|\n",
                bvh->size(), width, height, repeat);
    // The viewer's light (from the camera's upper left) and one nudged off it.
    const Camera camera(params, width, height);
    const Vec3d light = light_direction(ShadingSettings{}, camera);
    const Vec3d nudged = normalize(light + 0.05 * camera.right());
    const auto median_shade = [&](bool shadows, bool alternate_light) {
      Renderer renderer;
      RenderSettings s;
      s.width = width, s.height = height;
      s.shading.shadows = shadows;
      renderer.render(bvh, params, s);  // the trace the frames below reuse
      std::vector<double> shade_ms;
      std::uint64_t shadow_rays = 0;
      for (int r = 0; r < repeat; ++r) {
        s.shading.ambient = r % 2 == 0 ? 0.35f : 0.3f;  // what a refresh changes: the ambient term
        if (alternate_light) s.shading.light_direction = r % 2 == 0 ? light : nudged;
        const Frame frame = renderer.render(bvh, params, s);
        shade_ms.push_back(frame.timings.shade_ms);
        shadow_rays = frame.shadow_rays;
      }
      std::sort(shade_ms.begin(), shade_ms.end());
      return std::pair(shade_ms[shade_ms.size() / 2], shadow_rays);
    };
    const struct {
      const char* label;
      bool shadows, alternate_light;
    } rows[] = {{"shadows, the light changes every frame (shadow rays traced)", true, true},
                {"shadows, the same light (shadows kept)", true, false},
                {"no shadows", false, false}};
    for (const auto& row : rows) {
      const auto [ms, rays] = median_shade(row.shadows, row.alternate_light);
      std::printf("| %s | %.1f | %llu |\n", row.label, ms, static_cast<unsigned long long>(rays));
    }
  });
}

}  // namespace
}  // namespace vicinity

int main(int argc, char** argv) {
  using namespace vicinity;
  int width = 1280, height = 720, repeat = 3;
  std::uint64_t random_n = 1000000, fireball_n = 955464, baked_light_n = 0, reshade_n = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--repeat") == 0) repeat = std::max(1, std::atoi(argv[i + 1]));
    if (std::strcmp(argv[i], "--random") == 0) random_n = std::strtoull(argv[i + 1], nullptr, 10);
    if (std::strcmp(argv[i], "--fireball") == 0) fireball_n = std::strtoull(argv[i + 1], nullptr, 10);
    if (std::strcmp(argv[i], "--baked-light") == 0) baked_light_n = std::strtoull(argv[i + 1], nullptr, 10);
    if (std::strcmp(argv[i], "--reshade") == 0) reshade_n = std::strtoull(argv[i + 1], nullptr, 10);
  }
  if (reshade_n > 0) {
    bench_reshade(reshade_n, width, height, repeat);
    return 0;
  }
  if (baked_light_n > 0) {
    bench_baked_light(baked_light_n, width, height, repeat);
    return 0;
  }
  bench_scene("random (gen random -n 1000000)", generated(GeneratorKind::Random, random_n), width, height, repeat);
  bench_scene("fireball (gen fireball -n 955464)", generated(GeneratorKind::Fireball, fireball_n), width, height, repeat);
  return 0;
}
