#include "bake/ParticleBaker.h"

#include <algorithm>

#include "textures/TexelMask.h"
#include "math/Rng.h"
#include "textures/UvMapping.h"

namespace vicinity {

namespace {
// The random streams: the bake proper, the hidden-particle probe and the live estimate each
// have their own, so adding one never changes the others' rays.
constexpr std::uint64_t kProbeStream = 0x9e3779b97f4a7c15ull;
constexpr std::uint64_t kEstimateStream = 0xc2b2ae3d27d4eb4full;
}  // namespace

ParticleBaker::ParticleBaker(const SphereBvh& bvh, const SphereGrid& grid, const BakeSettings& settings)
    : bvh_(bvh), grid_(grid), settings_(settings), res_(settings.resolution), sampler_(bvh, grid, settings),
      outside_before_(static_cast<std::size_t>(res_) * res_) {}

int ParticleBaker::mark_inside(std::uint32_t prim, std::uint8_t* inside, std::uint64_t& inside_count) {
  const Vec3d c(bvh_.centre(prim));
  const double r = bvh_.radius(prim);
  int outside = 0;
  for (int j = 0; j < res_; ++j)
    for (int i = 0; i < res_; ++i) {
      const int texel = j * res_ + i;
      inside[texel] = 0;
      if (settings_.inside_test == InsideTest::exact) {
        const Vec3d d = direction_of_uv((i + 0.5) / res_, (j + 0.5) / res_);
        if (grid_.inside_another(Vec3f(c + d * r), prim)) {
          inside[texel] = 1;
          ++inside_count;
          continue;
        }
      }
      outside_before_[static_cast<std::size_t>(texel)] = static_cast<std::uint32_t>(outside);
      ++outside;
    }
  return outside;
}

bool ParticleBaker::bake(std::uint32_t prim, const ParticleRows& rows, std::uint64_t& inside_count) {
  const std::uint64_t id = bvh_.scene().source_id(bvh_.particle(prim));
  const bool with_light = settings_.light.has_value();
  float* const ao = rows.ao.data();
  std::uint8_t* const inside = rows.inside.data();
  float* const light = rows.light.data();
  interrupted_ = false;
  sampler_.begin_particle(prim);
  const int outside = mark_inside(prim, inside, inside_count);
  bool any_inside = outside < res_ * res_;
  const std::size_t texels = static_cast<std::size_t>(res_) * res_;
  // Leave out hidden particles: a few rays per texel first, on a stream of their own so a bake
  // with the probe gives the same textures as one without wherever the particle is visible.
  if (settings_.hidden_probe > 0 && outside > 0) {
    const bool escapes = probe_escapes(id, inside, [](int) { return true; });
    if (interrupted_) return false;
    if (!escapes) {
      std::fill(ao, ao + texels, 0.f);
      if (with_light) std::fill(light, light + texels, 0.f);
      return false;
    }
    sampler_.clear_sums();
  }
  Rng rng(settings_.seed, id);
  for (int j = 0; j < res_; ++j)
    for (int i = 0; i < res_; ++i) {
      std::uint8_t& flag = inside[j * res_ + i];
      if (flag) continue;
      if (stop_now()) return false;
      if (settings_.inside_test != InsideTest::back_faces) {
        sampler_.sample(i, j, res_, settings_.samples, rng, with_light);
      } else if (sampler_.sample_back_faces(i, j, settings_.samples, rng)) {
        flag = 1;
        any_inside = true;
        ++inside_count;
      }
    }
  sampler_.flush();
  for (std::size_t k = 0; k < texels; ++k) ao[k] = inside[k] ? 0.f : sampler_.mean(static_cast<int>(k));
  if (any_inside) dilate_inside(res_, rows.ao.first(texels), std::span<const std::uint8_t>(inside, texels), dilation_);
  if (with_light) {
    sampler_.flush_light();
    const float scale = settings_.light->intensity / static_cast<float>(settings_.samples);
    for (std::size_t k = 0; k < texels; ++k) light[k] = inside[k] ? 0.f : sampler_.light_sum(static_cast<int>(k)) * scale;
    if (any_inside) dilate_inside(res_, rows.light.first(texels), std::span<const std::uint8_t>(inside, texels), dilation_);
  }
  return true;
}

ParticleBaker::Texels ParticleBaker::bake_texels(std::uint32_t prim, std::span<const std::uint64_t> wanted, bool& visible,
                                                 const ParticleRows& rows, std::uint64_t& inside_count) {
  return bake_subset(prim, wanted, false, visible, rows, inside_count);
}

void ParticleBaker::bake_rest(std::uint32_t prim, std::span<const std::uint64_t> done, bool& visible, const ParticleRows& rows,
                              std::uint64_t& inside_count) {
  if (bake_subset(prim, done, true, visible, rows, inside_count) == Texels::texels && !interrupted_) finish_texels(rows);
}

ParticleBaker::Texels ParticleBaker::bake_subset(std::uint32_t prim, std::span<const std::uint64_t> mask, bool complement, bool& visible,
                                                 const ParticleRows& rows, std::uint64_t& inside_count) {
  const auto whole = [&] {
    visible = bake(prim, rows, inside_count);
    return Texels::whole;
  };
  // Texels that draw a varying count of numbers (adaptive sampling, the back-face test), and
  // baked light (a live bake has none), have no fixed offset in the stream.
  if (settings_.light || settings_.inside_test == InsideTest::back_faces || settings_.adaptive_tolerance > 0.f) return whole();
  const std::uint64_t id = bvh_.scene().source_id(bvh_.particle(prim));
  const int texels = res_ * res_;
  float* const ao = rows.ao.data();
  std::uint8_t* const inside = rows.inside.data();
  interrupted_ = false;
  std::uint64_t inside_here = 0;
  const int outside = mark_inside(prim, inside, inside_here);
  // The outside texels to bake: those the mask names, or (complement) those it does not.
  const auto wanted = [&](int k) { return !inside[k] && texel_mask::test(mask, k) != complement; };
  if (!complement)
    for (int k = 0; k < texels; ++k)
      if (inside[k] && texel_mask::test(mask, k)) return whole();
  inside_count += inside_here;
  for (int k = 0; k < texels; ++k)
    if (inside[k]) ao[k] = 0.f;
  sampler_.begin_particle(prim);

  if (!visible && settings_.hidden_probe > 0 && outside > 0) {
    const bool escapes = probe_escapes(id, inside, wanted);  // the wanted texels' rays first
    if (interrupted_) return Texels::texels;
    if (!escapes) {
      std::fill(ao, ao + texels, 0.f);  // what bake() gives a hidden particle
      return Texels::whole;
    }
    visible = true;
    sampler_.clear_sums();
  }

  const std::uint64_t per_texel = TexelRays::draws(settings_.samples, false);
  Rng rng(settings_.seed, id);
  std::uint64_t position = 0;  // outside texels whose numbers the stream has passed
  for (int k = 0; k < texels; ++k) {
    if (!wanted(k)) continue;
    if (stop_now()) return Texels::texels;
    const std::uint64_t at = outside_before_[static_cast<std::size_t>(k)];
    rng.advance((at - position) * per_texel);
    sampler_.sample(k % res_, k / res_, res_, settings_.samples, rng);
    position = at + 1;
  }
  sampler_.flush();
  for (int k = 0; k < texels; ++k)
    if (wanted(k)) ao[k] = sampler_.mean(k);
  return Texels::texels;
}

template <typename FirstPass>
bool ParticleBaker::probe_escapes(std::uint64_t id, const std::uint8_t* inside, FirstPass first_pass) {
  // Whether any ray escaped, not whether any light came back: a dark sky bottom is not cover.
  const std::uint64_t per_texel = TexelRays::draws(settings_.hidden_probe, false);
  const std::uint64_t escaped_before = sampler_.counters().escaped;
  const auto escaped = [&] { return sampler_.counters().escaped != escaped_before; };
  const int texels = res_ * res_;
  for (const bool pass : {true, false}) {
    for (int k = 0; k < texels && !escaped(); ++k) {
      if (inside[k] || static_cast<bool>(first_pass(k)) != pass) continue;
      if (stop_now()) return false;
      // The texel's rays at their offset in the probe's stream: the same rays in any order.
      Rng probe(settings_.seed ^ kProbeStream, id);
      probe.advance(per_texel * outside_before_[static_cast<std::size_t>(k)]);
      sampler_.sample(k % res_, k / res_, res_, settings_.hidden_probe, probe);
    }
  }
  sampler_.flush();
  return escaped();
}

void ParticleBaker::finish_texels(const ParticleRows& rows) {
  const std::size_t texels = static_cast<std::size_t>(res_) * res_;
  const std::span<const std::uint8_t> inside = rows.inside.first(texels);
  if (std::find(inside.begin(), inside.end(), std::uint8_t{1}) != inside.end()) dilate_inside(res_, rows.ao.first(texels), inside, dilation_);
}

void ParticleBaker::estimate(std::uint32_t prim, int res, int rays, std::span<float> ao) {
  const Vec3d c(bvh_.centre(prim));
  const double r = bvh_.radius(prim);
  const std::uint64_t id = bvh_.scene().source_id(bvh_.particle(prim));
  const std::size_t texels = static_cast<std::size_t>(res) * res;
  estimate_inside_.assign(texels, 0);
  sampler_.begin_particle(prim);
  Rng rng(settings_.seed ^ kEstimateStream, id);
  bool any_inside = false;
  const std::uint64_t escaped_before = sampler_.counters().escaped;
  for (int j = 0; j < res; ++j)
    for (int i = 0; i < res; ++i) {
      const Vec3d d = direction_of_uv((i + 0.5) / res, (j + 0.5) / res);
      if (settings_.inside_test != InsideTest::off && grid_.inside_another(Vec3f(c + d * r), prim)) {
        estimate_inside_[static_cast<std::size_t>(j * res + i)] = 1;
        any_inside = true;
        continue;
      }
      sampler_.sample(i, j, res, rays, rng);
    }
  sampler_.flush();
  if (sampler_.counters().escaped == escaped_before) {
    std::fill(ao.begin(), ao.begin() + static_cast<std::ptrdiff_t>(texels), 0.f);
    return;
  }
  for (std::size_t k = 0; k < texels; ++k) ao[k] = estimate_inside_[k] ? 0.f : sampler_.mean(static_cast<int>(k));
  if (any_inside) dilate_inside(res, ao.first(texels), estimate_inside_, dilation_);
}

}  // namespace vicinity
