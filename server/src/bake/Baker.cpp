#include "bake/Baker.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "bake/Dilation.h"
#include "bake/NeighbourCulling.h"
#include "bake/TexelRays.h"
#include "base/InputError.h"
#include "math/Rng.h"
#include "textures/UvMapping.h"
#include "trace/RayPacket.h"
#include "trace/SphereGrid.h"

namespace vicinity {

namespace {

// Rows handed to the sink at a time: at least 2048, and 256 per worker thread, so each chunk's
// barrier (its rows are written in order) idles few of many threads although particles differ
// widely in cost (a buried particle's rays are culled, a surface particle's traced).
std::size_t chunk_particles() {
  return std::max<std::size_t>(2048, 256 * static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()));
}
constexpr int kLanes = 16;
constexpr int kSelectionMinRays = 16;  // fewer rays per texel: test them against all neighbours

// Up to 16 occlusion rays for rtcOccluded16, each remembering its texel, the value it adds if
// it escapes, and whether the neighbour test already said blocked (verify mode traces those too).
struct OcclusionPacket {
  alignas(64) RTCRay16 rays{};  // unused lanes too: Debian's Embree asserts on garbage in them
  int valid[kLanes];
  int texel[kLanes];
  float value[kLanes];
  bool culled[kLanes];
  int lanes = 0;

  // Returns true when the packet is full and must be traced.
  bool add(const Vec3f& origin, const Vec3f& direction, float tfar, int texel_index, float escaped_value, bool culled_here) {
    set_ray(rays, lanes, origin, direction, tfar);
    valid[lanes] = -1;
    texel[lanes] = texel_index;
    value[lanes] = escaped_value;
    culled[lanes] = culled_here;
    return ++lanes == kLanes;
  }

  // Traces the lanes and calls escaped(texel, value) for each ray that escapes and was not culled;
  // returns how many culled rays escaped (disagreements of the neighbour test with Embree).
  template <typename Escaped>
  std::uint64_t trace(RTCScene scene, RTCIntersectContext* context, Escaped escaped) {
    if (lanes == 0) return 0;
    for (int l = lanes; l < kLanes; ++l) valid[l] = 0;
    rtcOccluded16(valid, scene, context, &rays);
    std::uint64_t disagreements = 0;
    for (int l = 0; l < lanes; ++l) {
      const bool free = rays.tfar[l] >= 0.f;
      if (culled[l]) disagreements += free;
      else if (free) escaped(texel[l], value[l]);
    }
    lanes = 0;
    return disagreements;
  }
};

// Per-thread state for baking one particle at a time; nothing in the loop allocates.
struct ParticleBaker {
  const SphereBvh& bvh;
  const SphereGrid& grid;
  const BakeSettings& settings;
  Background background;
  int res, samples;
  float tfar;
  std::vector<float> sums, squares;  // per texel: sum and sum of squares of the ray contributions
  std::vector<int> counts;           // per texel: rays traced (fewer than `samples` when adaptive)
  TexelRays texel_rays;
  std::vector<std::int32_t> blocked;  // per ray of the texel: stopped by a near neighbour
  NearNeighbours neighbours;
  struct Cone {
    Vec3f axis;
    float cos_half_angle, sin_half_angle;
  };
  std::vector<Cone> texel_cones;  // per texel: the cone of its normals (the same for every particle)
  DilationScratch dilation;
  RTCIntersectContext context;
  OcclusionPacket packet;  // AO rays: value = the background's luminance
  std::uint64_t rays = 0, culled = 0, disagreements = 0;
  std::uint64_t escaped_rays = 0;  // the hidden-particle probe asks whether any escaped

  // Baked direct light: the texel's sample origins that face the light, all with direction l,
  // as a TexelRays batch so NearNeighbours::mark_blocked tests them like the AO rays; its own
  // packet, so the AO packets (and sums) are exactly those of a bake without light.
  bool with_light = false;
  Vec3f light_direction{0, 0, 1};
  TexelRays light_batch;
  std::vector<float> light_weight;         // per batch ray: n.l > 0
  std::vector<std::int32_t> light_blocked;
  std::vector<float> light_sums;           // per texel: sum of n.l over the samples that see the light
  OcclusionPacket light_packet;  // value = n.l
  std::uint64_t light_rays = 0, light_culled = 0;

  ParticleBaker(const SphereBvh& b, const SphereGrid& g, const BakeSettings& s)
      : bvh(b), grid(g), settings(s), background(s.background), res(s.resolution), samples(s.samples),
        texel_rays(std::max(s.samples, s.hidden_probe)), light_batch(s.samples) {
    background.up = normalize(background.up);
    if (s.light) {
      with_light = true;
      light_direction = Vec3f(normalize(s.light->direction));
      const auto n = static_cast<std::size_t>(s.samples);
      light_weight.resize(n);
      light_blocked.resize(n);
      // Every light ray has the same direction: written once here, only origins change.
      std::fill(light_batch.dx.begin(), light_batch.dx.end(), light_direction.x);
      std::fill(light_batch.dy.begin(), light_batch.dy.end(), light_direction.y);
      std::fill(light_batch.dz.begin(), light_batch.dz.end(), light_direction.z);
    }
    tfar = std::numeric_limits<float>::infinity();
    sums.resize(static_cast<std::size_t>(res) * res);
    if (with_light) light_sums.resize(sums.size());
    squares.resize(sums.size());
    counts.resize(sums.size());
    blocked.resize(static_cast<std::size_t>(texel_rays.capacity()));
    for (int j = 0; j < res; ++j)
      for (int i = 0; i < res; ++i) {
        // The farthest normal from the centre's is at a corner: along a parallel or a meridian
        // the angle grows monotonically away from the texel's centre.
        const Vec3d axis = direction_of_uv((i + 0.5) / res, (j + 0.5) / res);
        double half_angle = 0;
        for (int corner = 0; corner < 4; ++corner) {
          const Vec3d d = direction_of_uv(static_cast<double>(i + corner % 2) / res, static_cast<double>(j + corner / 2) / res);
          half_angle = std::max(half_angle, std::acos(std::clamp(dot(axis, d), -1.0, 1.0)));
        }
        half_angle = std::min(std::numbers::pi, half_angle * 1.001 + 1e-6);
        texel_cones.push_back({Vec3f(axis), static_cast<float>(std::cos(half_angle)), static_cast<float>(std::sin(half_angle))});
      }
    rtcInitIntersectContext(&context);
  }

  void flush() {
    disagreements += packet.trace(bvh.handle(), &context, [&](int texel, float v) {
      ++escaped_rays;
      sums[static_cast<std::size_t>(texel)] += v;
      squares[static_cast<std::size_t>(texel)] += v * v;
    });
  }

  void flush_light() {
    disagreements += light_packet.trace(bvh.handle(), &context, [&](int texel, float w) { light_sums[static_cast<std::size_t>(texel)] += w; });
  }

  // The direct light of `texel` from the sample origins now in texel_rays (all `samples` of
  // them, also when adaptive sampling traced fewer AO rays): one unbounded shadow ray towards l
  // from each origin whose normal (origin - centre) / lift faces l. `selected`: the near
  // neighbours are already selected for this texel (they hold for any ray into the normal's
  // hemisphere, and n.l > 0 puts l there).
  void sample_light(int texel, bool selected) {
    const int count = texel_rays.size();
    const Vec3f c = texel_rays.centre();
    const float inv_lift = 1.f / texel_rays.lift();
    const Vec3f l = light_direction;
    // Compaction without a branch: every origin is written, only those facing l are kept.
    int m = 0;
    for (int k = 0; k < count; ++k) {
      const auto at = static_cast<std::size_t>(k);
      const float w = ((texel_rays.ox[at] - c.x) * l.x + (texel_rays.oy[at] - c.y) * l.y + (texel_rays.oz[at] - c.z) * l.z) * inv_lift;
      const auto to = static_cast<std::size_t>(m);
      light_batch.ox[to] = texel_rays.ox[at], light_batch.oy[to] = texel_rays.oy[at], light_batch.oz[to] = texel_rays.oz[at];
      light_weight[to] = w;
      m += w > 0.f;
    }
    if (m == 0) return;
    light_rays += static_cast<std::uint64_t>(m);
    if (settings.neighbour_culling && !selected) {
      const Cone& cone = texel_cones[static_cast<std::size_t>(texel)];
      neighbours.select_for_texel(cone.axis, cone.cos_half_angle, cone.sin_half_angle, texel_rays.lift());
    }
    const bool culling = settings.neighbour_culling && neighbours.selected() > 0;
    if (culling) neighbours.mark_blocked(light_batch, 0, m, std::nullopt, light_blocked.data());
    constexpr float kUnbounded = std::numeric_limits<float>::infinity();
    for (int k = 0; k < m; ++k) {
      const bool culled_here = culling && light_blocked[static_cast<std::size_t>(k)] != 0;
      if (culled_here) {
        ++light_culled;
        if (!settings.verify_culling) continue;  // in shadow: adds nothing
      }
      if (light_packet.add(light_batch.origin(k), l, kUnbounded, texel, light_weight[static_cast<std::size_t>(k)], culled_here))
        flush_light();
    }
  }

  // Resolves rays [first, last) of the texel's batch: the near neighbours answer the rays they
  // stop; the rest go to Embree in packets of 16 (which may mix texels), adding to sums[texel].
  void resolve(int first, int last, int texel) {
    rays += static_cast<std::uint64_t>(last - first);
    const bool culling = settings.neighbour_culling && neighbours.selected() > 0;
    if (culling) neighbours.mark_blocked(texel_rays, first, last, settings.max_distance ? std::optional<float>(tfar) : std::nullopt, blocked.data());
    for (int k = first; k < last; ++k) {
      const bool culled_here = culling && blocked[static_cast<std::size_t>(k)] != 0;
      if (culled_here) {
        ++culled;
        if (!settings.verify_culling) continue;  // occluded: adds nothing
      }
      if (packet.add(texel_rays.origin(k), texel_rays.direction(k), tfar, texel, texel_rays.luminance[static_cast<std::size_t>(k)],
                     culled_here))
        flush();
    }
  }

  // Traces `count` rays of texel (i, j) from `rng`; escaping rays add to sums[texel]. Adaptive
  // sampling resolves `adaptive_min` rays, then batches of 16 until the standard error of the
  // mean is below the tolerance.
  // With `light`, also bakes the texel's direct light from the same origins (sample_light).
  void sample_texel(int i, int j, int count, Rng& rng, bool light = false) {
    const int texel = j * res + i;
    const bool adaptive = settings.adaptive_tolerance > 0.f && count == samples;
    texel_rays.generate(i, j, res, count, rng, background, adaptive);
    if (settings.neighbour_culling && count < kSelectionMinRays) {
      neighbours.select_all();
    } else if (settings.neighbour_culling) {
      const Cone& cone = texel_cones[static_cast<std::size_t>(texel)];
      neighbours.select_for_texel(cone.axis, cone.cos_half_angle, cone.sin_half_angle, texel_rays.lift());
    }
    if (light) sample_light(texel, count >= kSelectionMinRays);
    if (!adaptive) {
      resolve(0, count, texel);
      counts[static_cast<std::size_t>(texel)] = count;
      return;
    }
    int traced = std::min(count, settings.adaptive_min);
    resolve(0, traced, texel);
    while (traced < count) {
      flush();
      const double mean = sums[static_cast<std::size_t>(texel)] / traced;
      const double variance = std::max(0.0, squares[static_cast<std::size_t>(texel)] / traced - mean * mean) * traced / (traced - 1);
      if (std::sqrt(variance / traced) < settings.adaptive_tolerance) break;
      const int next = std::min(count, traced + kLanes);
      resolve(traced, next, texel);
      traced = next;
    }
    counts[static_cast<std::size_t>(texel)] = traced;
  }

  // The 2004 method's inside test: traces the texel's `count` rays to their closest hit, sums the
  // escaping ones and returns whether at least back_face_fraction of them hit a back face (their
  // origin lies inside the sphere they hit).
  bool sample_texel_back_faces(int i, int j, int count, Rng& rng) {
    const int texel = j * res + i;
    texel_rays.generate(i, j, res, count, rng, background, false);
    if (with_light) sample_light(texel, false);
    int back_faces = 0;
    alignas(64) RTCRayHit16 hits{};  // unused lanes too (as rays above)
    int valid[kLanes];
    for (int first = 0; first < count; first += kLanes) {
      const int n = std::min(kLanes, count - first);
      for (int l = 0; l < kLanes; ++l) {
        valid[l] = l < n ? -1 : 0;
        if (l >= n) continue;
        set_ray(hits.ray, l, texel_rays.origin(first + l), texel_rays.direction(first + l), tfar);
        hits.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, bvh.handle(), &context, &hits);
      for (int l = 0; l < n; ++l) {
        if (hits.hit.geomID[l] == RTC_INVALID_GEOMETRY_ID) {
          ++escaped_rays;
          const float v = texel_rays.luminance[static_cast<std::size_t>(first + l)];
          sums[static_cast<std::size_t>(texel)] += v;
          squares[static_cast<std::size_t>(texel)] += v * v;
          continue;
        }
        const Vec3f d = texel_rays.direction(first + l);
        back_faces += hits.hit.Ng_x[l] * d.x + hits.hit.Ng_y[l] * d.y + hits.hit.Ng_z[l] * d.z > 0.f;
      }
    }
    rays += static_cast<std::uint64_t>(count);
    counts[static_cast<std::size_t>(texel)] = count;
    return static_cast<float>(back_faces) >= settings.back_face_fraction * static_cast<float>(count);
  }

  // Bakes primitive `prim` into ao / inside (res*res each). Returns false when the particle was
  // left out as hidden (every texel 0).
  // `light`: res*res direct-light values, written when settings.light is set.
  bool bake(std::uint32_t prim, float* ao, std::uint8_t* inside, float* light, std::uint64_t& inside_count) {
    const Vec3d c(bvh.centre(prim));
    const double r = bvh.radius(prim);
    texel_rays.set_sphere(bvh.centre(prim), bvh.radius(prim));
    if (settings.max_distance) tfar = static_cast<float>(*settings.max_distance * r);
    const std::uint64_t id = bvh.scene().source_id(bvh.particle(prim));
    std::fill(sums.begin(), sums.end(), 0.f);
    std::fill(squares.begin(), squares.end(), 0.f);
    std::fill(light_sums.begin(), light_sums.end(), 0.f);
    if (settings.neighbour_culling) neighbours.gather(grid, bvh, prim, settings.neighbour_reach * bvh.radius(prim));
    bool any_inside = false;
    int outside = 0;
    for (int j = 0; j < res; ++j)
      for (int i = 0; i < res; ++i) {
        const int texel = j * res + i;
        inside[texel] = 0;
        if (settings.inside_test == InsideTest::exact) {
          const Vec3d d = direction_of_uv((i + 0.5) / res, (j + 0.5) / res);
          if (grid.inside_another(Vec3f(c + d * r), prim)) {
            inside[texel] = 1;
            any_inside = true;
            ++inside_count;
            continue;
          }
        }
        ++outside;
      }
    const std::size_t texels = sums.size();
    // Leave out hidden particles: a few rays per texel first, on a stream of their own so a bake
    // with the probe gives the same textures as one without wherever the particle is visible.
    if (settings.hidden_probe > 0 && outside > 0) {
      Rng probe(settings.seed ^ 0x9e3779b97f4a7c15ull, id);
      const std::uint64_t escaped_before = escaped_rays;
      for (int j = 0; j < res; ++j)
        for (int i = 0; i < res; ++i)
          if (!inside[j * res + i]) sample_texel(i, j, settings.hidden_probe, probe);
      flush();
      // Whether any ray escaped, not whether any light came back: a dark sky bottom is not cover.
      if (escaped_rays == escaped_before) {
        std::fill(ao, ao + texels, 0.f);
        if (with_light) std::fill(light, light + texels, 0.f);
        return false;
      }
      std::fill(sums.begin(), sums.end(), 0.f);
      std::fill(squares.begin(), squares.end(), 0.f);
    }
    Rng rng(settings.seed, id);
    for (int j = 0; j < res; ++j)
      for (int i = 0; i < res; ++i) {
        std::uint8_t& flag = inside[j * res + i];
        if (flag) continue;
        if (settings.inside_test != InsideTest::back_faces) {
          sample_texel(i, j, samples, rng, with_light);
        } else if (sample_texel_back_faces(i, j, samples, rng)) {
          flag = 1;
          any_inside = true;
          ++inside_count;
        }
      }
    flush();
    for (std::size_t k = 0; k < texels; ++k) ao[k] = inside[k] ? 0.f : sums[k] / static_cast<float>(counts[k]);
    if (any_inside) dilate_inside(res, std::span<float>(ao, texels), std::span<const std::uint8_t>(inside, texels), dilation);
    if (with_light) {
      flush_light();
      const float scale = settings.light->intensity / static_cast<float>(samples);
      for (std::size_t k = 0; k < texels; ++k) light[k] = inside[k] ? 0.f : light_sums[k] * scale;
      if (any_inside) dilate_inside(res, std::span<float>(light, texels), std::span<const std::uint8_t>(inside, texels), dilation);
    }
    return true;
  }
};

}  // namespace

struct ChunkBaker::State {
  const SphereBvh& bvh;
  const BakeSettings& settings;
  std::size_t texels;
  SphereGrid grid;  // for the inside test
  tbb::enumerable_thread_specific<ParticleBaker> bakers;
  std::vector<float> ao, light;
  std::vector<std::uint8_t> inside;

  State(const SphereBvh& b, const BakeSettings& s)
      : bvh(b), settings(s), texels(static_cast<std::size_t>(s.resolution) * s.resolution), grid(b),
        bakers([this] { return ParticleBaker(bvh, grid, settings); }) {}
};

ChunkBaker::ChunkBaker(const SphereBvh& bvh, const BakeSettings& settings) {
  if (const std::string problem = settings.validate(); !problem.empty()) throw InputError("bake: " + problem);
  state_ = std::make_unique<State>(bvh, settings);
}

ChunkBaker::~ChunkBaker() = default;

bool ChunkBaker::bake(std::uint64_t first, std::size_t count, BakeProgress& progress, const BakeSink& sink) {
  State& st = *state_;
  const BakeSettings& settings = st.settings;
  const std::size_t texels = st.texels;
  if (first > st.bvh.size() || count > st.bvh.size() - first) throw std::out_of_range("ChunkBaker::bake: range past the BVH");
  st.ao.resize(count * texels);
  st.inside.resize(count * texels);
  st.light.resize(settings.light ? count * texels : 0);
  float* const ao = st.ao.data();
  std::uint8_t* const inside = st.inside.data();
  float* const light = st.light.data();
  // Tasks of 8 particles (a few ms), not the auto partitioner's hundreds: TBB moves a worker from
  // a bake job's low-priority arena to the render arena only between tasks, so a task's length
  // is how long an interactive frame may wait for that thread.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 8), [&](const tbb::blocked_range<std::size_t>& range) {
    ParticleBaker& baker = st.bakers.local();
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      if (progress.cancel.load(std::memory_order_relaxed)) return;
      std::uint64_t inside_count = 0;
      const std::uint64_t rays_before = baker.rays, culled_before = baker.culled, disagreements_before = baker.disagreements;
      const std::uint64_t light_before = baker.light_rays, light_culled_before = baker.light_culled;
      float* light_row = settings.light ? light + k * texels : nullptr;
      if (!baker.bake(static_cast<std::uint32_t>(first + k), ao + k * texels, inside + k * texels, light_row, inside_count))
        progress.hidden_particles.fetch_add(1, std::memory_order_relaxed);
      progress.rays.fetch_add(baker.rays - rays_before, std::memory_order_relaxed);
      progress.culled_rays.fetch_add(baker.culled - culled_before, std::memory_order_relaxed);
      progress.light_rays.fetch_add(baker.light_rays - light_before, std::memory_order_relaxed);
      progress.light_culled_rays.fetch_add(baker.light_culled - light_culled_before, std::memory_order_relaxed);
      progress.culling_disagreements.fetch_add(baker.disagreements - disagreements_before, std::memory_order_relaxed);
      progress.inside_texels.fetch_add(inside_count, std::memory_order_relaxed);
      progress.particles_done.fetch_add(1, std::memory_order_relaxed);
    }
  }, tbb::simple_partitioner());
  if (progress.cancel.load()) return false;
  sink(first, count, std::span<const float>(st.ao), std::span<const std::uint8_t>(st.inside), std::span<const float>(st.light));
  return true;
}

BakeResult bake(const SphereBvh& bvh, const BakeSettings& settings, BakeProgress& progress, const BakeSink& sink) {
  ChunkBaker baker(bvh, settings);  // validates the settings
  const std::size_t n = bvh.size();
  const std::size_t chunk = chunk_particles();
  BakeResult result;
  const auto rows = [&](std::uint64_t first, std::size_t count, std::span<const float> ao, std::span<const std::uint8_t> inside,
                        std::span<const float> light) {
    for (const float v : ao) result.ao_max = std::max(result.ao_max, v);
    for (const float v : light) result.light_max = std::max(result.light_max, v);
    sink(first, count, ao, inside, light);
  };
  for (std::size_t first = 0; first < n; first += chunk) {
    if (!baker.bake(first, std::min(chunk, n - first), progress, rows)) {
      result.cancelled = true;
      break;
    }
  }
  result.rays = progress.rays.load();
  result.inside_texels = progress.inside_texels.load();
  result.culled_rays = progress.culled_rays.load();
  result.culling_disagreements = progress.culling_disagreements.load();
  result.hidden_particles = progress.hidden_particles.load();
  result.light_rays = progress.light_rays.load();
  result.light_culled_rays = progress.light_culled_rays.load();
  return result;
}

}  // namespace vicinity
