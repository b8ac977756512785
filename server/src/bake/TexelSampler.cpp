#include "bake/TexelSampler.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "textures/UvMapping.h"

namespace vicinity {

namespace {
constexpr int kSelectionMinRays = 16;  // fewer rays per texel: test them against all neighbours
constexpr float kUnbounded = std::numeric_limits<float>::infinity();
}  // namespace

TexelSampler::TexelSampler(const SphereBvh& bvh, const SphereGrid& grid, const BakeSettings& settings)
    : bvh_(bvh), grid_(grid), settings_(settings), background_(settings.background), res_(settings.resolution),
      samples_(settings.samples), tfar_(kUnbounded), texel_rays_(std::max(settings.samples, settings.hidden_probe)),
      light_batch_(settings.samples) {
  background_.up = normalize(background_.up);
  const std::size_t texels = static_cast<std::size_t>(res_) * res_;
  if (settings.light) {
    with_light_ = true;
    light_direction_ = Vec3f(normalize(settings.light->direction));
    const auto n = static_cast<std::size_t>(settings.samples);
    light_weight_.resize(n);
    light_blocked_.resize(n);
    // Every light ray has the same direction: written once here, only origins change.
    std::fill(light_batch_.dx.begin(), light_batch_.dx.end(), light_direction_.x);
    std::fill(light_batch_.dy.begin(), light_batch_.dy.end(), light_direction_.y);
    std::fill(light_batch_.dz.begin(), light_batch_.dz.end(), light_direction_.z);
    light_sums_.resize(texels);
  }
  sums_.resize(texels);
  squares_.resize(texels);
  counts_.resize(texels);
  blocked_.resize(static_cast<std::size_t>(texel_rays_.capacity()));
  texel_cones_.reserve(texels);
  for (int j = 0; j < res_; ++j)
    for (int i = 0; i < res_; ++i) {
      // The farthest normal from the centre's is at a corner: along a parallel or a meridian
      // the angle grows monotonically away from the texel's centre.
      const Vec3d axis = direction_of_uv((i + 0.5) / res_, (j + 0.5) / res_);
      double half_angle = 0;
      for (int corner = 0; corner < 4; ++corner) {
        const Vec3d d = direction_of_uv(static_cast<double>(i + corner % 2) / res_, static_cast<double>(j + corner / 2) / res_);
        half_angle = std::max(half_angle, std::acos(std::clamp(dot(axis, d), -1.0, 1.0)));
      }
      half_angle = std::min(std::numbers::pi, half_angle * 1.001 + 1e-6);
      texel_cones_.push_back({Vec3f(axis), static_cast<float>(std::cos(half_angle)), static_cast<float>(std::sin(half_angle))});
    }
  rtcInitIntersectContext(&context_);
}

void TexelSampler::begin_particle(std::uint32_t prim) {
  texel_rays_.set_sphere(bvh_.centre(prim), bvh_.radius(prim));
  if (settings_.max_distance) tfar_ = static_cast<float>(*settings_.max_distance * static_cast<double>(bvh_.radius(prim)));
  clear_sums();
  std::fill(light_sums_.begin(), light_sums_.end(), 0.f);
  // A particle whose bake was interrupted (ParticleBaker::set_stop) leaves rays in the packets.
  packet_.lanes = 0;
  light_packet_.lanes = 0;
  // Gathered on the first texel that traces a ray: a particle whose texels are all inside
  // others (most of them, where every sphere overlaps thousands) never needs its neighbours.
  prim_ = prim;
  neighbours_pending_ = settings_.neighbour_culling;
}

void TexelSampler::gather_neighbours() {
  if (!neighbours_pending_) return;
  neighbours_.gather(grid_, bvh_, prim_, settings_.neighbour_reach * bvh_.radius(prim_));
  neighbours_pending_ = false;
}

void TexelSampler::clear_sums() {
  std::fill(sums_.begin(), sums_.end(), 0.f);
  std::fill(squares_.begin(), squares_.end(), 0.f);
}

void TexelSampler::flush() {
  counters_.disagreements += packet_.trace(bvh_.handle(), &context_, [&](int texel, float v) {
    ++counters_.escaped;
    sums_[static_cast<std::size_t>(texel)] += v;
    squares_[static_cast<std::size_t>(texel)] += v * v;
  });
}

void TexelSampler::flush_light() {
  counters_.disagreements +=
      light_packet_.trace(bvh_.handle(), &context_, [&](int texel, float w) { light_sums_[static_cast<std::size_t>(texel)] += w; });
}

// The direct light of `texel` from the sample origins now in texel_rays_ (all `samples` of them,
// also when adaptive sampling traced fewer AO rays): one unbounded shadow ray towards l from each
// origin whose normal (origin - centre) / lift faces l. `selected`: the near neighbours are
// already selected for this texel (they hold for any ray into the normal's hemisphere, and
// n.l > 0 puts l there).
void TexelSampler::sample_light(int texel, bool selected) {
  const int count = texel_rays_.size();
  const Vec3f c = texel_rays_.centre();
  const float inv_lift = 1.f / texel_rays_.lift();
  const Vec3f l = light_direction_;
  // Compaction without a branch: every origin is written, only those facing l are kept.
  int m = 0;
  for (int k = 0; k < count; ++k) {
    const auto at = static_cast<std::size_t>(k);
    const float w = ((texel_rays_.ox[at] - c.x) * l.x + (texel_rays_.oy[at] - c.y) * l.y + (texel_rays_.oz[at] - c.z) * l.z) * inv_lift;
    const auto to = static_cast<std::size_t>(m);
    light_batch_.ox[to] = texel_rays_.ox[at], light_batch_.oy[to] = texel_rays_.oy[at], light_batch_.oz[to] = texel_rays_.oz[at];
    light_weight_[to] = w;
    m += w > 0.f;
  }
  if (m == 0) return;
  counters_.light_rays += static_cast<std::uint64_t>(m);
  gather_neighbours();
  if (settings_.neighbour_culling && !selected) {
    const Cone& cone = texel_cones_[static_cast<std::size_t>(texel)];
    neighbours_.select_for_texel(cone.axis, cone.cos_half_angle, cone.sin_half_angle, texel_rays_.lift());
  }
  const bool culling = settings_.neighbour_culling && neighbours_.selected() > 0;
  if (culling) neighbours_.mark_blocked(light_batch_, 0, m, std::nullopt, light_blocked_.data());
  for (int k = 0; k < m; ++k) {
    const bool culled_here = culling && light_blocked_[static_cast<std::size_t>(k)] != 0;
    if (culled_here) {
      ++counters_.light_culled;
      if (!settings_.verify_culling) continue;  // in shadow: adds nothing
    }
    if (light_packet_.add(light_batch_.origin(k), l, kUnbounded, texel, light_weight_[static_cast<std::size_t>(k)], culled_here))
      flush_light();
  }
}

// Resolves rays [first, last) of the texel's batch: the near neighbours answer the rays they
// stop; the rest go to Embree in packets of 16 (which may mix texels), adding to sums_[texel].
void TexelSampler::resolve(int first, int last, int texel) {
  counters_.rays += static_cast<std::uint64_t>(last - first);
  const bool culling = settings_.neighbour_culling && neighbours_.selected() > 0;
  if (culling)
    neighbours_.mark_blocked(texel_rays_, first, last, settings_.max_distance ? std::optional<float>(tfar_) : std::nullopt, blocked_.data());
  for (int k = first; k < last; ++k) {
    const bool culled_here = culling && blocked_[static_cast<std::size_t>(k)] != 0;
    if (culled_here) {
      ++counters_.culled;
      if (!settings_.verify_culling) continue;  // occluded: adds nothing
    }
    if (packet_.add(texel_rays_.origin(k), texel_rays_.direction(k), tfar_, texel, texel_rays_.luminance[static_cast<std::size_t>(k)],
                    culled_here))
      flush();
  }
}

void TexelSampler::sample(int i, int j, int res, int count, Rng& rng, bool light) {
  const int texel = j * res + i;
  const bool own_resolution = res == res_;
  const bool adaptive = settings_.adaptive_tolerance > 0.f && count == samples_ && own_resolution;
  const bool select_cone = own_resolution && count >= kSelectionMinRays;
  texel_rays_.generate(i, j, res, count, rng, background_, adaptive);
  gather_neighbours();
  if (settings_.neighbour_culling && !select_cone) {
    neighbours_.select_all();
  } else if (settings_.neighbour_culling) {
    const Cone& cone = texel_cones_[static_cast<std::size_t>(texel)];
    neighbours_.select_for_texel(cone.axis, cone.cos_half_angle, cone.sin_half_angle, texel_rays_.lift());
  }
  if (light) sample_light(texel, select_cone);
  if (!adaptive) {
    resolve(0, count, texel);
    counts_[static_cast<std::size_t>(texel)] = count;
    return;
  }
  int traced = std::min(count, settings_.adaptive_min);
  resolve(0, traced, texel);
  while (traced < count) {
    flush();
    const double mean = sums_[static_cast<std::size_t>(texel)] / traced;
    const double variance = std::max(0.0, squares_[static_cast<std::size_t>(texel)] / traced - mean * mean) * traced / (traced - 1);
    if (std::sqrt(variance / traced) < settings_.adaptive_tolerance) break;
    const int next = std::min(count, traced + OcclusionPacket::kLanes);
    resolve(traced, next, texel);
    traced = next;
  }
  counts_[static_cast<std::size_t>(texel)] = traced;
}

bool TexelSampler::sample_back_faces(int i, int j, int count, Rng& rng) {
  constexpr int kLanes = OcclusionPacket::kLanes;
  const int texel = j * res_ + i;
  texel_rays_.generate(i, j, res_, count, rng, background_, false);
  if (with_light_) sample_light(texel, false);
  int back_faces = 0;
  alignas(64) RTCRayHit16 hits{};  // unused lanes too: see OcclusionPacket
  alignas(64) int valid[kLanes];  // Embree loads the mask as one aligned vector
  for (int first = 0; first < count; first += kLanes) {
    const int n = std::min(kLanes, count - first);
    for (int l = 0; l < kLanes; ++l) {
      valid[l] = l < n ? -1 : 0;
      if (l >= n) continue;
      set_ray(hits.ray, l, texel_rays_.origin(first + l), texel_rays_.direction(first + l), tfar_);
      hits.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, bvh_.handle(), &context_, &hits);
    for (int l = 0; l < n; ++l) {
      if (hits.hit.geomID[l] == RTC_INVALID_GEOMETRY_ID) {
        ++counters_.escaped;
        const float v = texel_rays_.luminance[static_cast<std::size_t>(first + l)];
        sums_[static_cast<std::size_t>(texel)] += v;
        squares_[static_cast<std::size_t>(texel)] += v * v;
        continue;
      }
      const Vec3f d = texel_rays_.direction(first + l);
      back_faces += hits.hit.Ng_x[l] * d.x + hits.hit.Ng_y[l] * d.y + hits.hit.Ng_z[l] * d.z > 0.f;
    }
  }
  counters_.rays += static_cast<std::uint64_t>(count);
  counts_[static_cast<std::size_t>(texel)] = count;
  return static_cast<float>(back_faces) >= settings_.back_face_fraction * static_cast<float>(count);
}

}  // namespace vicinity
