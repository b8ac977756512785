#include "bake/Baker.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "bake/Dilation.h"
#include "bake/Sampling.h"
#include "base/InputError.h"
#include "math/Rng.h"
#include "textures/UvMapping.h"
#include "trace/RayPacket.h"
#include "trace/SphereGrid.h"

namespace vicinity {

namespace {

constexpr std::size_t kChunkParticles = 2048;  // rows handed to the sink at a time
constexpr int kLanes = 16;

// Per-thread state for baking one particle at a time; nothing in the loop allocates.
struct ParticleBaker {
  const SphereBvh& bvh;
  const SphereGrid& grid;
  const BakeSettings& settings;
  Background background;
  int res, samples, strata;  // strata: side of the jitter pattern (0 when samples is not a square)
  float tfar;
  std::vector<float> sums, squares;  // per texel: sum and sum of squares of the ray contributions
  std::vector<int> counts;           // per texel: rays traced (fewer than `samples` when adaptive)
  std::vector<std::uint16_t> permutation, order;
  DilationScratch dilation;
  RTCIntersectContext context;
  alignas(64) RTCRay16 packet;
  int valid[kLanes];
  int texel_of_lane[kLanes];
  float luminance_of_lane[kLanes];
  bool culled_lane[kLanes];
  int lanes = 0;
  std::uint64_t rays = 0, culled = 0, disagreements = 0;
  std::uint64_t escaped_rays = 0;  // the hidden-particle probe asks whether any escaped
  // The current particle's near neighbours, structure of arrays for the culling loop.
  std::vector<std::uint32_t> neighbour_ids;
  std::vector<float> nx, ny, nz, nr2;

  ParticleBaker(const SphereBvh& b, const SphereGrid& g, const BakeSettings& s)
      : bvh(b), grid(g), settings(s), background(s.background), res(s.resolution), samples(s.samples) {
    background.up = normalize(background.up);
    const int root = static_cast<int>(std::lround(std::sqrt(static_cast<double>(samples))));
    strata = root * root == samples ? root : 0;
    tfar = std::numeric_limits<float>::infinity();
    sums.resize(static_cast<std::size_t>(res) * res);
    squares.resize(sums.size());
    counts.resize(sums.size());
    permutation.resize(static_cast<std::size_t>(std::max(samples, s.hidden_probe)));
    order.resize(permutation.size());
    rtcInitIntersectContext(&context);
  }

  void flush() {
    if (lanes == 0) return;
    for (int l = lanes; l < kLanes; ++l) valid[l] = 0;
    rtcOccluded16(valid, bvh.handle(), &context, &packet);
    for (int l = 0; l < lanes; ++l) {
      const bool escaped = packet.tfar[l] >= 0.f;
      if (culled_lane[l]) {
        disagreements += escaped;  // verify mode: the neighbour test said blocked
      } else if (escaped) {
        ++escaped_rays;
        const float v = luminance_of_lane[l];
        sums[static_cast<std::size_t>(texel_of_lane[l])] += v;
        squares[static_cast<std::size_t>(texel_of_lane[l])] += v * v;
      }
    }
    lanes = 0;
  }

  void gather_neighbours(std::uint32_t prim) {
    grid.neighbours(prim, settings.neighbour_reach * bvh.radius(prim), neighbour_ids);
    nx.clear(), ny.clear(), nz.clear(), nr2.clear();
    for (std::uint32_t k : neighbour_ids) {
      const Vec3f c = bvh.centre(k);
      const float r = bvh.radius(k);
      nx.push_back(c.x), ny.push_back(c.y), nz.push_back(c.z), nr2.push_back(r * r);
    }
  }

  // True when the ray meets one of the near neighbours before tfar (any hit occludes). The same
  // test as trace/SphereIntersect.h (discriminant from the perpendicular, not b^2 - c), in float
  // and branch-free over the neighbours so it vectorises; unbounded rays need no square root.
  bool blocked_by_neighbour(const Vec3f& o, const Vec3f& d) const {
    const std::size_t n = nx.size();
    const float* __restrict cx = nx.data();
    const float* __restrict cy = ny.data();
    const float* __restrict cz = nz.data();
    const float* __restrict r2 = nr2.data();
    int blocked = 0;
    if (!settings.max_distance) {
      for (std::size_t k = 0; k < n; ++k) {
        const float fx = o.x - cx[k], fy = o.y - cy[k], fz = o.z - cz[k];
        const float b = fx * d.x + fy * d.y + fz * d.z;  // < 0: the centre is ahead
        const float px = fx - b * d.x, py = fy - b * d.y, pz = fz - b * d.z;
        const float perp2 = px * px + py * py + pz * pz;
        const float inside = fx * fx + fy * fy + fz * fz - r2[k];
        blocked |= static_cast<int>(inside < 0.f) | (static_cast<int>(b < 0.f) & static_cast<int>(perp2 < r2[k]));
      }
      return blocked != 0;
    }
    for (std::size_t k = 0; k < n; ++k) {
      const float fx = o.x - cx[k], fy = o.y - cy[k], fz = o.z - cz[k];
      const float b = fx * d.x + fy * d.y + fz * d.z;
      const float px = fx - b * d.x, py = fy - b * d.y, pz = fz - b * d.z;
      const float perp2 = px * px + py * py + pz * pz;
      const float inside = fx * fx + fy * fy + fz * fz - r2[k];
      const float t_near = -b - std::sqrt(std::max(0.f, r2[k] - perp2));
      blocked |= static_cast<int>(inside < 0.f) |
                 (static_cast<int>(b < 0.f) & static_cast<int>(perp2 < r2[k]) & static_cast<int>(t_near <= tfar));
    }
    return blocked != 0;
  }

  void add_ray(const Vec3d& origin, const Vec3d& direction, int texel) {
    ++rays;
    bool culled_here = false;
    if (settings.neighbour_culling && blocked_by_neighbour(Vec3f(origin), Vec3f(direction))) {
      ++culled;
      if (!settings.verify_culling) return;  // occluded: adds nothing
      culled_here = true;
    }
    culled_lane[lanes] = culled_here;
    set_ray(packet, lanes, Vec3f(origin), Vec3f(direction), tfar);
    valid[lanes] = -1;
    texel_of_lane[lanes] = texel;
    luminance_of_lane[lanes] = background.luminance(direction);
    if (++lanes == kLanes) flush();
  }

  // The sample's two jittered numbers in [0, 1): stratum k of a strata x strata pattern, or
  // plain random numbers when `samples` is not a square.
  void jittered(Rng& rng, int k, double& a, double& b) const {
    if (strata == 0) {
      a = rng.uniform_double();
      b = rng.uniform_double();
      return;
    }
    a = (k % strata + rng.uniform_double()) / strata;
    b = (k / strata + rng.uniform_double()) / strata;
  }

  // Traces `count` rays of texel (i, j): origins jittered over the texel, directions
  // cosine-distributed, both from `rng`; escaping rays add to sums[texel] (in flush()).
  void sample_texel(int i, int j, int count, Rng& rng, const Vec3d& c, double r, double offset) {
    const int texel = j * res + i;
    const int saved_strata = strata;
    if (count != samples) {  // the probe: its own pattern
      const int root = static_cast<int>(std::lround(std::sqrt(static_cast<double>(count))));
      strata = root * root == count ? root : 0;
    }
    // Directions use their own jitter strata, shuffled against the positions' strata.
    for (int k = 0; k < count; ++k) permutation[static_cast<std::size_t>(k)] = static_cast<std::uint16_t>(k);
    for (int k = count - 1; k > 0; --k)
      std::swap(permutation[static_cast<std::size_t>(k)], permutation[rng.uniform_below(static_cast<std::uint32_t>(k + 1))]);
    const bool adaptive = settings.adaptive_tolerance > 0.f && count == samples;
    if (adaptive) {  // an early stop must not favour part of the texel: visit position strata randomly too
      for (int k = 0; k < count; ++k) order[static_cast<std::size_t>(k)] = static_cast<std::uint16_t>(k);
      for (int k = count - 1; k > 0; --k)
        std::swap(order[static_cast<std::size_t>(k)], order[rng.uniform_below(static_cast<std::uint32_t>(k + 1))]);
    }
    int traced = 0;
    for (int k = 0; k < count; ++k) {
      double su, sv, r1, r2;
      jittered(rng, adaptive ? order[static_cast<std::size_t>(k)] : k, su, sv);
      jittered(rng, permutation[static_cast<std::size_t>(k)], r1, r2);
      // Single-precision trigonometry: a float direction is exact to 6e-8 of the radius.
      const Vec3d n(direction_of_uv(static_cast<float>((i + su) / res), static_cast<float>((j + sv) / res)));
      Vec3d t, b;
      orthonormal_basis(n, t, b);
      add_ray(c + n * (r + offset), cosine_direction(n, t, b, r1, r2), texel);
      ++traced;
      if (adaptive && traced >= settings.adaptive_min && (traced - settings.adaptive_min) % kLanes == 0 && traced < count) {
        flush();
        const double mean = sums[static_cast<std::size_t>(texel)] / traced;
        const double variance = std::max(0.0, squares[static_cast<std::size_t>(texel)] / traced - mean * mean) * traced / (traced - 1);
        if (std::sqrt(variance / traced) < settings.adaptive_tolerance) break;
      }
    }
    counts[static_cast<std::size_t>(texel)] = traced;
    strata = saved_strata;
  }

  // Bakes primitive `prim` into ao / inside (res*res each). Returns false when the particle was
  // left out as hidden (every texel 0).
  bool bake(std::uint32_t prim, float* ao, std::uint8_t* inside, std::uint64_t& inside_count) {
    const Vec3d c(bvh.centre(prim));
    const double r = bvh.radius(prim);
    const double offset = 1e-3 * r;
    if (settings.max_distance) tfar = static_cast<float>(*settings.max_distance * r);
    const std::uint64_t id = bvh.scene().source_id(bvh.particle(prim));
    std::fill(sums.begin(), sums.end(), 0.f);
    std::fill(squares.begin(), squares.end(), 0.f);
    if (settings.neighbour_culling) gather_neighbours(prim);
    bool any_inside = false;
    int outside = 0;
    for (int j = 0; j < res; ++j)
      for (int i = 0; i < res; ++i) {
        const int texel = j * res + i;
        inside[texel] = 0;
        if (settings.classify_inside) {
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
          if (!inside[j * res + i]) sample_texel(i, j, settings.hidden_probe, probe, c, r, offset);
      flush();
      // Whether any ray escaped, not whether any light came back: a dark sky bottom is not cover.
      if (escaped_rays == escaped_before) {
        std::fill(ao, ao + texels, 0.f);
        return false;
      }
      std::fill(sums.begin(), sums.end(), 0.f);
      std::fill(squares.begin(), squares.end(), 0.f);
    }
    Rng rng(settings.seed, id);
    for (int j = 0; j < res; ++j)
      for (int i = 0; i < res; ++i)
        if (!inside[j * res + i]) sample_texel(i, j, samples, rng, c, r, offset);
    flush();
    for (std::size_t k = 0; k < texels; ++k) ao[k] = inside[k] ? 0.f : sums[k] / static_cast<float>(counts[k]);
    if (any_inside) dilate_inside(res, std::span<float>(ao, texels), std::span<const std::uint8_t>(inside, texels), dilation);
    return true;
  }
};

}  // namespace

BakeResult bake(const SphereBvh& bvh, const BakeSettings& settings, BakeProgress& progress, const BakeSink& sink) {
  if (const std::string problem = settings.validate(); !problem.empty()) throw InputError("bake: " + problem);
  const std::size_t texels = static_cast<std::size_t>(settings.resolution) * settings.resolution;
  const std::size_t n = bvh.size();
  std::vector<float> ao(std::min(n, kChunkParticles) * texels);
  std::vector<std::uint8_t> inside(ao.size());
  const SphereGrid grid(bvh);  // for the inside test
  tbb::enumerable_thread_specific<ParticleBaker> bakers([&] { return ParticleBaker(bvh, grid, settings); });
  BakeResult result;
  for (std::size_t first = 0; first < n; first += kChunkParticles) {
    const std::size_t count = std::min(kChunkParticles, n - first);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 8), [&](const tbb::blocked_range<std::size_t>& range) {
      ParticleBaker& baker = bakers.local();
      for (std::size_t k = range.begin(); k != range.end(); ++k) {
        if (progress.cancel.load(std::memory_order_relaxed)) return;
        std::uint64_t inside_count = 0;
        const std::uint64_t rays_before = baker.rays, culled_before = baker.culled, disagreements_before = baker.disagreements;
        if (!baker.bake(static_cast<std::uint32_t>(first + k), ao.data() + k * texels, inside.data() + k * texels, inside_count))
          progress.hidden_particles.fetch_add(1, std::memory_order_relaxed);
        progress.rays.fetch_add(baker.rays - rays_before, std::memory_order_relaxed);
        progress.culled_rays.fetch_add(baker.culled - culled_before, std::memory_order_relaxed);
        progress.culling_disagreements.fetch_add(baker.disagreements - disagreements_before, std::memory_order_relaxed);
        progress.inside_texels.fetch_add(inside_count, std::memory_order_relaxed);
        progress.particles_done.fetch_add(1, std::memory_order_relaxed);
      }
    });
    if (progress.cancel.load()) {
      result.cancelled = true;
      break;
    }
    for (std::size_t k = 0; k < count * texels; ++k) result.ao_max = std::max(result.ao_max, ao[k]);
    sink(first, count, std::span<const float>(ao.data(), count * texels), std::span<const std::uint8_t>(inside.data(), count * texels));
  }
  result.rays = progress.rays.load();
  result.inside_texels = progress.inside_texels.load();
  result.culled_rays = progress.culled_rays.load();
  result.culling_disagreements = progress.culling_disagreements.load();
  result.hidden_particles = progress.hidden_particles.load();
  return result;
}

}  // namespace vicinity
