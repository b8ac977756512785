// bench_bake: error against run time for the bake's samples per texel.
//   1. Two unit spheres 3 apart: RMSE of every texel in the analytic regime against the exact
//      cosine-weighted visibility 1 - cos(theta) sin^2(alpha) averaged over the texel.
//   2. A dense MPM-like block (touching spheres on a cubic lattice): RMSE against a S = 400
//      reference bake of the same scene.
// For S in {1, 4, 9, 16, 25, 49, 100, 400}: bake seconds, rays, Mrays/s and RMSE, as Markdown.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <numbers>
#include <vector>

#include "bake/Baker.h"
#include "bake/TexelRays.h"
#include "textures/TextureSet.h"
#include "TextureLevels.h"
#include "scene/Generators.h"
#include "scene/SceneBuilder.h"
#include "textures/UvMapping.h"
#include "trace/RayPacket.h"

namespace vicinity {
namespace {

struct Run {
  std::vector<float> ao;
  double seconds = 0;
  double cpu_seconds = 0;  // all threads: on a shared machine, less noisy than wall time
  std::uint64_t rays = 0;
};

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// The raw Embree rate on the bake's own rays: TexelRays with the bake's random streams, for
// every outside-or-not texel of every `stride`-th particle, stored first, then traced with
// nothing but rtcOccluded16 in packets of 16, in parallel. Only the tracing is timed.
struct RawRate {
  double mrays_per_s = 0, cpu_mrays_per_s = 0, blocked = 0;
  std::uint64_t rays = 0;
};
// The bake's own rays (TexelRays with the bake's random streams) for every texel of every
// `stride`-th particle, about `target_rays` of them, stored so that tracing can be timed alone.
struct StoredRays {
  std::vector<float> o[3], d[3];
  std::size_t size() const { return o[0].size(); }
};
StoredRays bake_rays(const SphereBvh& bvh, int samples, std::size_t target_rays = 4'000'000) {
  const int res = 16;
  const std::size_t per_particle = static_cast<std::size_t>(res * res * samples);
  const std::size_t stride = std::max<std::size_t>(1, bvh.size() * per_particle / target_rays);
  StoredRays out;
  TexelRays rays(samples);
  const Background background;
  for (std::size_t prim = 0; prim < bvh.size(); prim += stride) {
    rays.set_sphere(bvh.centre(static_cast<std::uint32_t>(prim)), bvh.radius(static_cast<std::uint32_t>(prim)));
    Rng rng(0, bvh.scene().source_id(bvh.particle(static_cast<std::uint32_t>(prim))));
    for (int j = 0; j < res; ++j)
      for (int i = 0; i < res; ++i) {
        rays.generate(i, j, res, samples, rng, background, false);
        for (int k = 0; k < samples; ++k) {
          const Vec3f a = rays.origin(k), b = rays.direction(k);
          out.o[0].push_back(a.x), out.o[1].push_back(a.y), out.o[2].push_back(a.z);
          out.d[0].push_back(b.x), out.d[1].push_back(b.y), out.d[2].push_back(b.z);
        }
      }
  }
  return out;
}

// The raw Embree rate: nothing but rtcOccluded16 on the stored rays, in parallel.
RawRate raw_occluded_rate(RTCScene scene, const StoredRays& rays) {
  const std::size_t n = rays.size(), packets = (n + 15) / 16;
  std::atomic<std::uint64_t> blocked{0};
  const double cpu0 = process_cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, packets, 64), [&](const tbb::blocked_range<std::size_t>& range) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    alignas(64) RTCRay16 packet;
    int valid[16];
    std::uint64_t local = 0;
    for (std::size_t p = range.begin(); p != range.end(); ++p) {
      for (int l = 0; l < 16; ++l) {
        const std::size_t k = p * 16 + static_cast<std::size_t>(l);
        valid[l] = k < n ? -1 : 0;
        if (k < n)
          set_ray(packet, l, {rays.o[0][k], rays.o[1][k], rays.o[2][k]}, {rays.d[0][k], rays.d[1][k], rays.d[2][k]},
                  std::numeric_limits<float>::infinity());
      }
      rtcOccluded16(valid, scene, &context, &packet);
      for (int l = 0; l < 16; ++l) local += valid[l] && packet.tfar[l] < 0.f;
    }
    blocked += local;
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = process_cpu_seconds() - cpu0;
  return {static_cast<double>(n) / seconds / 1e6, static_cast<double>(n) / cpu / 1e6,
          static_cast<double>(blocked.load()) / static_cast<double>(n), n};
}

// A table row of the fireball-full mode: the raw rate on this scene's bake rays.
void print_raw_rate_row(EmbreeDevice& device, const Scene& scene) {
  const SphereBvh bvh(device, scene, select(scene, {}));
  const RawRate raw = raw_occluded_rate(bvh.handle(), bake_rays(bvh, 49));
  std::printf("| fireball | %zu | raw rtcOccluded16 on the bake's rays (%.3g of them) | %.2f Mrays/s (CPU %.2f) | %.1f%% blocked |\n",
              scene.size(), static_cast<double>(raw.rays), raw.mrays_per_s, raw.cpu_mrays_per_s, 100.0 * raw.blocked);
}

// The same spheres as Embree user geometry with our own any-hit sphere test (the issue asks how
// it compares with the built-in sphere points, which Embree traces through its curve path).
class UserSpheres {
 public:
  UserSpheres(const EmbreeDevice& device, const SphereBvh& bvh) : bvh_(bvh), scene_(rtcNewScene(device.handle())) {
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_MEDIUM);
    RTCGeometry geometry = rtcNewGeometry(device.handle(), RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(geometry, static_cast<unsigned>(bvh.size()));
    rtcSetGeometryUserData(geometry, this);
    rtcSetGeometryBoundsFunction(geometry, &UserSpheres::bounds, this);
    rtcSetGeometryOccludedFunction(geometry, &UserSpheres::occluded);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene_, geometry);
    rtcReleaseGeometry(geometry);
    const auto t0 = std::chrono::steady_clock::now();
    rtcCommitScene(scene_);
    build_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  ~UserSpheres() { rtcReleaseScene(scene_); }
  UserSpheres(const UserSpheres&) = delete;
  UserSpheres& operator=(const UserSpheres&) = delete;
  RTCScene handle() const { return scene_; }
  double build_ms() const { return build_ms_; }

 private:
  static void bounds(const RTCBoundsFunctionArguments* args) {
    const auto* self = static_cast<const UserSpheres*>(args->geometryUserPtr);
    const Vec3f c = self->bvh_.centre(args->primID);
    const float r = self->bvh_.radius(args->primID);
    *args->bounds_o = {c.x - r, c.y - r, c.z - r, 0.f, c.x + r, c.y + r, c.z + r, 0.f};
  }
  static void occluded(const RTCOccludedFunctionNArguments* args) {
    const auto* self = static_cast<const UserSpheres*>(args->geometryUserPtr);
    const Vec3f c = self->bvh_.centre(args->primID);
    const float r = self->bvh_.radius(args->primID), r2 = r * r;
    for (unsigned i = 0; i < args->N; ++i) {
      if (args->valid[i] != -1) continue;
      RTCRayN* ray = args->ray;
      const Vec3f o{RTCRayN_org_x(ray, args->N, i), RTCRayN_org_y(ray, args->N, i), RTCRayN_org_z(ray, args->N, i)};
      const Vec3f d{RTCRayN_dir_x(ray, args->N, i), RTCRayN_dir_y(ray, args->N, i), RTCRayN_dir_z(ray, args->N, i)};
      const Vec3f f = o - c;
      const float b = dot(f, d), dd = dot(d, d);
      const Vec3f perp = f - d * (b / dd);
      const float disc = r2 - dot(perp, perp);
      if (disc < 0.f) continue;
      const float root = std::sqrt(disc * dd);
      const float t0 = (-b - root) / dd, t1 = (-b + root) / dd;
      const float tnear = RTCRayN_tnear(ray, args->N, i), tfar = RTCRayN_tfar(ray, args->N, i);
      if ((t0 >= tnear && t0 <= tfar) || (t1 >= tnear && t1 <= tfar)) RTCRayN_tfar(ray, args->N, i) = -std::numeric_limits<float>::infinity();
    }
  }

  const SphereBvh& bvh_;
  RTCScene scene_;
  double build_ms_ = 0;
};

Run run_bake(EmbreeDevice& device, const Scene& scene, int samples, bool culling = true, BakeResult* details = nullptr,
             bool verify = false, int probe = 0, float adaptive = 0.f, std::optional<BakedLight> light = std::nullopt) {
  Run run;
  const SphereBvh bvh(device, scene, select(scene, {}));
  BakeSettings s;
  s.samples = samples;
  s.neighbour_culling = culling;
  s.verify_culling = verify;
  s.hidden_probe = probe;
  s.adaptive_tolerance = adaptive;
  s.light = light;
  BakeProgress progress;
  const double cpu0 = process_cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  const BakeResult result = bake(bvh, s, progress, [&](std::uint64_t, std::size_t, std::span<const float> ao, std::span<const std::uint8_t>, std::span<const float>) {
    run.ao.insert(run.ao.end(), ao.begin(), ao.end());
  });
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.cpu_seconds = process_cpu_seconds() - cpu0;
  run.rays = result.rays;
  if (details) *details = result;
  return run;
}

// The error leaving out hidden particles adds: RMSE over all texels, and over the texels of the
// particles the probe kept (which must match the full bake).
struct LeaveOutError {
  double all = 0, visible = 0;
};
LeaveOutError leave_out_error(const Run& full, const Run& probed, std::size_t particles) {
  double all = 0, visible = 0;
  std::size_t visible_texels = 0;
  for (std::size_t k = 0; k < particles; ++k) {
    bool left_out = true;
    for (std::size_t t = 0; t < 256; ++t) left_out = left_out && probed.ao[k * 256 + t] == 0.f;
    for (std::size_t t = 0; t < 256; ++t) {
      const double d = full.ao[k * 256 + t] - probed.ao[k * 256 + t];
      all += d * d;
      if (!left_out) visible += d * d, ++visible_texels;
    }
  }
  return {std::sqrt(all / static_cast<double>(full.ao.size())),
          visible_texels ? std::sqrt(visible / static_cast<double>(visible_texels)) : 0.0};
}

double analytic_texel(int i, int j, int res, const Vec3d& occluder) {
  double sum = 0;
  const int g = 12;
  for (int b = 0; b < g; ++b)
    for (int a = 0; a < g; ++a) {
      const Vec3d n = direction_of_uv((i + (a + 0.5) / g) / res, (j + (b + 0.5) / g) / res);
      const Vec3d to = occluder - n;
      const double d = length(to), alpha = std::asin(1.0 / d), theta = std::acos(dot(n, to) / d);
      if (theta + alpha <= std::numbers::pi / 2) sum += 1.0 - std::cos(theta) * std::sin(alpha) * std::sin(alpha);
      else if (theta >= std::numbers::pi / 2 + alpha) sum += 1.0;
      else return -1;
    }
  return sum / (g * g);
}

}  // namespace
}  // namespace vicinity

int main(int argc, char** argv) {
  using namespace vicinity;
  std::uint64_t dense_n = 2000, leave_out_n = 20000, fireball_full = 0, raw_fireball = 0;
  bool culling_only = false;  // --culling-only: just the culling table (for profiling the ray loop)
  for (int i = 1; i < argc; ++i) culling_only = culling_only || std::strcmp(argv[i], "--culling-only") == 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--dense") == 0) dense_n = std::strtoull(argv[i + 1], nullptr, 10);
    if (std::strcmp(argv[i], "--leave-out") == 0) leave_out_n = std::strtoull(argv[i + 1], nullptr, 10);
    if (std::strcmp(argv[i], "--fireball-full") == 0) fireball_full = std::strtoull(argv[i + 1], nullptr, 10);
    if (std::strcmp(argv[i], "--raw-fireball") == 0) raw_fireball = std::strtoull(argv[i + 1], nullptr, 10);
  }
  EmbreeDevice device;
  tbb::task_arena arena;
  // --light N: only the baked-direct-light table (bake with and without light, N-particle fireball).
  std::uint64_t light_n = 0;
  for (int i = 1; i + 1 < argc; i += 2)
    if (std::strcmp(argv[i], "--light") == 0) light_n = std::strtoull(argv[i + 1], nullptr, 10);
  if (light_n > 0) {
    arena.execute([&] {
      GeneratorParams q;
      q.count = light_n;
      const Scene scene = generate(GeneratorKind::Fireball, q);
      std::printf("### Baked direct light (fireball %zu, 16x16, S=49, best of 3)\n\n| bake | s | AO rays | light rays | light rays culled | "
                  "Mrays/s (all rays) |\n|---|---|---|---|---|---|\n",
                  scene.size());
      for (const bool with_light : {false, true}) {
        Run best;
        BakeResult details;
        best.seconds = 1e30;
        for (int r = 0; r < 3; ++r) {
          BakeResult result;
          Run run = run_bake(device, scene, 49, true, &result, false, 0, 0.f,
                             with_light ? std::optional<BakedLight>(BakedLight{{0.3, -0.5, 0.8}, 1.f}) : std::nullopt);
          if (run.seconds < best.seconds) best = std::move(run), details = result;
        }
        const double all = static_cast<double>(details.rays + details.light_rays);
        std::printf("| %s | %.2f | %.4g | %.4g | %.1f%% | %.2f |\n", with_light ? "AO + light (--light 0.3,-0.5,0.8)" : "AO only", best.seconds,
                    static_cast<double>(details.rays), static_cast<double>(details.light_rays),
                    details.light_rays ? 100.0 * static_cast<double>(details.light_culled_rays) / static_cast<double>(details.light_rays) : 0.0,
                    all / best.seconds / 1e6);
      }
    });
    return 0;
  }
  if (raw_fireball > 0) {  // only the raw Embree rate on a fireball's bake rays (quick)
    arena.execute([&] {
      GeneratorParams q;
      q.count = raw_fireball;
      const Scene scene = generate(GeneratorKind::Fireball, q);
      print_raw_rate_row(device, scene);
    });
    return 0;
  }
  if (fireball_full > 0) {  // the full-size bake, both ways (long: run on its own)
    arena.execute([&] {
      GeneratorParams q;
      q.count = fireball_full;
      const Scene scene = generate(GeneratorKind::Fireball, q);
      BakeResult full_result, probe_result;
      const Run probed = run_bake(device, scene, 49, true, &probe_result, false, 4);
      const Run full = run_bake(device, scene, 49, true, &full_result);
      const LeaveOutError error = leave_out_error(full, probed, scene.size());
      print_raw_rate_row(device, scene);
      std::printf("| fireball | %zu | every sample traced (culling on) | %.1f s (CPU %.1f s) | %.3g rays | %.2f Mrays/s | %.1f%% culled |\n",
                  scene.size(), full.seconds, full.cpu_seconds, static_cast<double>(full.rays), static_cast<double>(full.rays) / full.seconds / 1e6,
                  100.0 * static_cast<double>(full_result.culled_rays) / static_cast<double>(full_result.rays));
      std::printf("| fireball | %zu | + hidden-particle probe | %.1f s (CPU %.1f s) | %.3g rays | %llu left out | RMSE all %.5f, visible %.5f |\n",
                  scene.size(), probed.seconds, probed.cpu_seconds, static_cast<double>(probed.rays),
                  static_cast<unsigned long long>(probe_result.hidden_particles), error.all, error.visible);
    });
    return 0;
  }
  arena.execute([&] {
    const int samples[] = {1, 4, 9, 16, 25, 49, 100, 400};
    if (!culling_only) {

    ColumnLayout layout;
    layout.has_radius = true;
    SceneBuilder builder("two spheres", "bench", {}, layout);
    const double a[3] = {0, 0, 0}, b[3] = {0, 0, 3};
    builder.add(a, 1.0, nullptr, RecordRef::line(1));
    builder.add(b, 1.0, nullptr, RecordRef::line(2));
    const Scene pair = std::move(builder).finish();
    std::vector<double> expected(256);
    for (int j = 0; j < 16; ++j)
      for (int i = 0; i < 16; ++i) expected[static_cast<std::size_t>(j * 16 + i)] = analytic_texel(i, j, 16, {0, 0, 3});
    std::printf("### Two spheres (analytic), 16x16 texels\n\n| S | bake s | rays | Mrays/s | RMSE vs analytic |\n|---|---|---|---|---|\n");
    for (int s : samples) {
      const Run r = run_bake(device, pair, s);
      double sq = 0;
      int n = 0;
      for (std::size_t k = 0; k < 256; ++k)
        if (expected[k] >= 0) sq += (r.ao[k] - expected[k]) * (r.ao[k] - expected[k]), ++n;
      std::printf("| %d | %.4f | %llu | %.2f | %.5f |\n", s, r.seconds, static_cast<unsigned long long>(r.rays),
                  static_cast<double>(r.rays) / r.seconds / 1e6, std::sqrt(sq / n));
      std::fflush(stdout);
    }
    for (float tolerance : {0.05f, 0.02f, 0.01f}) {  // adaptive: 16 to 400 rays per texel
      const Run r = run_bake(device, pair, 400, true, nullptr, false, 0, tolerance);
      double sq = 0;
      int n = 0;
      for (std::size_t k = 0; k < 256; ++k)
        if (expected[k] >= 0) sq += (r.ao[k] - expected[k]) * (r.ao[k] - expected[k]), ++n;
      std::printf("| adaptive, standard error < %.2f (16..400) | %.4f | %llu | %.2f | %.5f |\n", tolerance, r.seconds,
                  static_cast<unsigned long long>(r.rays), static_cast<double>(r.rays) / r.seconds / 1e6, std::sqrt(sq / n));
    }

    GeneratorParams p;
    p.count = dense_n;
    const Scene dense = generate(GeneratorKind::Cylinder, p);
    std::printf("\n### Dense MPM-like lattice (gen cylinder -n %llu: %zu touching spheres), 16x16 texels\n\n",
                static_cast<unsigned long long>(dense_n), dense.size());
    const Run reference = run_bake(device, dense, 400);
    std::printf("| S | bake s | rays | Mrays/s | RMSE vs S=400 |\n|---|---|---|---|---|\n");
    for (int s : samples) {
      if (s == 400) {
        std::printf("| 400 (reference) | %.2f | %llu | %.2f | 0 |\n", reference.seconds, static_cast<unsigned long long>(reference.rays),
                    static_cast<double>(reference.rays) / reference.seconds / 1e6);
        continue;
      }
      const Run r = run_bake(device, dense, s);
      double sq = 0;
      for (std::size_t k = 0; k < r.ao.size(); ++k) sq += (r.ao[k] - reference.ao[k]) * (r.ao[k] - reference.ao[k]);
      std::printf("| %d | %.3f | %llu | %.2f | %.5f |\n", s, r.seconds, static_cast<unsigned long long>(r.rays),
                  static_cast<double>(r.rays) / r.seconds / 1e6, std::sqrt(sq / static_cast<double>(r.ao.size())));
      std::fflush(stdout);
    }
    for (float tolerance : {0.05f, 0.02f, 0.01f}) {
      const Run r = run_bake(device, dense, 400, true, nullptr, false, 0, tolerance);
      double sq = 0;
      for (std::size_t k = 0; k < r.ao.size(); ++k) sq += (r.ao[k] - reference.ao[k]) * (r.ao[k] - reference.ao[k]);
      std::printf("| adaptive, standard error < %.2f (16..400) | %.3f | %llu | %.2f | %.5f |\n", tolerance, r.seconds,
                  static_cast<unsigned long long>(r.rays), static_cast<double>(r.rays) / r.seconds / 1e6,
                  std::sqrt(sq / static_cast<double>(r.ao.size())));
      std::fflush(stdout);
    }

    }  // !culling_only

    // Exact neighbour culling against Embree alone, on the same rays (the same bake with the
    // neighbour test off), and how often the two answers differ (a verification run).
    std::printf("\n### Neighbour culling vs Embree alone and the raw Embree rate, S = 49, 16x16 texels\n\n");
    std::printf("Raw: the bake's own rays of a subset of particles (about 4M), stored, then nothing but rtcOccluded16. "
                "Rates are rays resolved per second of wall time (per second of CPU time, all threads, in brackets).\n\n");
    std::printf("| scene | spheres | raw rtcOccluded Mrays/s | blocked | Embree alone s | Mrays/s | with culling s | Mrays/s | vs raw | vs Embree alone | rays culled | answers differing | max texel difference |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    GeneratorParams fp;
    fp.count = 20000;
    const Scene fireball = generate(GeneratorKind::Fireball, fp);
    GeneratorParams cp;
    cp.count = 20000;
    const Scene cylinder = generate(GeneratorKind::Cylinder, cp);
    GeneratorParams rp;
    rp.count = 20000;
    rp.radius = 0.02;
    const Scene random = generate(GeneratorKind::Random, rp);
    struct UserRow {
      const char* name;
      RawRate builtin, user;
      double builtin_build_ms, user_build_ms;
    };
    std::vector<UserRow> user_rows;
    for (const auto& [name, scene] : {std::pair<const char*, const Scene*>{"cylinder lattice (touching)", &cylinder},
                                      {"fireball (jittered, overlapping)", &fireball},
                                      {"random, r = 0.02", &random}}) {
      RawRate raw, user;
      {
        const SphereBvh bvh(device, *scene, select(*scene, {}));
        const StoredRays rays = bake_rays(bvh, 49);
        raw = raw_occluded_rate(bvh.handle(), rays);
        const UserSpheres user_spheres(device, bvh);
        user = raw_occluded_rate(user_spheres.handle(), rays);
        user_rows.push_back({name, raw, user, bvh.stats().build_ms, user_spheres.build_ms()});
      }
      BakeResult plain_result, culled_result, verify_result;
      const Run plain = run_bake(device, *scene, 49, false, &plain_result);
      const Run culled = run_bake(device, *scene, 49, true, &culled_result);
      run_bake(device, *scene, 49, true, &verify_result, true);
      double max_diff = 0;
      for (std::size_t k = 0; k < plain.ao.size(); ++k) max_diff = std::max(max_diff, static_cast<double>(std::abs(plain.ao[k] - culled.ao[k])));
      const auto rate = [](const Run& r) { return static_cast<double>(r.rays) / r.seconds / 1e6; };
      const auto cpu_rate = [](const Run& r) { return static_cast<double>(r.rays) / r.cpu_seconds / 1e6; };
      std::printf("| %s | %zu | %.2f (%.2f) | %.1f%% | %.2f | %.2f (%.2f) | %.2f | %.2f (%.2f) | %.2fx (%.2fx) | %.2fx | %.1f%% | %llu in %.2e | %.4f |\n",
                  name, scene->size(), raw.mrays_per_s, raw.cpu_mrays_per_s, 100.0 * raw.blocked, plain.seconds, rate(plain),
                  cpu_rate(plain), culled.seconds, rate(culled), cpu_rate(culled), rate(culled) / raw.mrays_per_s,
                  cpu_rate(culled) / raw.cpu_mrays_per_s, plain.seconds / culled.seconds,
                  100.0 * static_cast<double>(culled_result.culled_rays) / static_cast<double>(culled_result.rays),
                  static_cast<unsigned long long>(verify_result.culling_disagreements), static_cast<double>(verify_result.culled_rays),
                  max_diff);
      std::fflush(stdout);
    }

    std::printf("\n### Embree built-in sphere points vs user geometry with our own sphere test, the same stored rays\n\n");
    std::printf("| scene | built-in Mrays/s (CPU) | user geometry Mrays/s (CPU) | user / built-in | blocked (both) | BVH build ms built-in / user |\n|---|---|---|---|---|---|\n");
    for (const UserRow& r : user_rows)
      std::printf("| %s | %.2f (%.2f) | %.2f (%.2f) | %.2fx | %.1f%% / %.1f%% | %.1f / %.1f |\n", r.name, r.builtin.mrays_per_s,
                  r.builtin.cpu_mrays_per_s, r.user.mrays_per_s, r.user.cpu_mrays_per_s, r.user.mrays_per_s / r.builtin.mrays_per_s,
                  100.0 * r.builtin.blocked, 100.0 * r.user.blocked, r.builtin_build_ms, r.user_build_ms);
    std::fflush(stdout);

    if (culling_only) return;
    // Leaving out hidden particles (a 4-ray probe per texel) against the full bake: time, rays,
    // and the error it adds, over all texels and over the visible ones (particles kept).
    std::printf("\n### Leave out hidden particles (4-ray probe) vs full bake, S = 49, 16x16, neighbour culling on\n\n");
    std::printf("| scene | spheres | full s | full rays | probe s | probe rays | speedup | left out | RMSE all texels | RMSE visible |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    struct {
      std::vector<float> ao;
      std::size_t particles = 0;
      float ao_max = 0.f;
    } fireball_full_bake;
    for (const auto& [name, count] : {std::pair<const char*, std::uint64_t>{"fireball", leave_out_n}, {"cylinder lattice", leave_out_n}}) {
      GeneratorParams q;
      q.count = count;
      const Scene scene = generate(name[0] == 'f' ? GeneratorKind::Fireball : GeneratorKind::Cylinder, q);
      BakeResult full_result, probe_result;
      const Run full = run_bake(device, scene, 49, true, &full_result);
      const Run probed = run_bake(device, scene, 49, true, &probe_result, false, 4);
      const LeaveOutError error = leave_out_error(full, probed, scene.size());
      std::printf("| %s | %zu | %.2f | %.3g | %.2f | %.3g | %.2fx | %llu | %.5f | %.5f |\n", name, scene.size(), full.seconds,
                  static_cast<double>(full.rays), probed.seconds, static_cast<double>(probed.rays), full.seconds / probed.seconds,
                  static_cast<unsigned long long>(probe_result.hidden_particles), error.all, error.visible);

      if (name[0] == 'f') fireball_full_bake = {full.ao, scene.size(), full_result.ao_max};
      std::fflush(stdout);
    }
    // Adaptive resolution at load (one value, 4x4 or 16x16 per particle, by a tolerance in 8-bit
    // steps): memory against the lookup error it adds (TextureLevels.h), on the fireball's full bake.
    print_texture_levels(fireball_full_bake.ao, fireball_full_bake.particles, 16, 2.f, fireball_full_bake.ao_max);
  });
  return 0;
}
