#include "bake/TexelRays.h"

#include <cmath>
#include <utility>

#include "bake/Sampling.h"
#include "base/Check.h"
#include "base/CpuDispatch.h"
#include "textures/UvMapping.h"

namespace vicinity {

namespace {

// Fisher-Yates over [0, count).
void shuffle(std::uint16_t* order, int count, Rng& rng) {
  for (int k = 0; k < count; ++k) order[k] = static_cast<std::uint16_t>(k);
  for (int k = count - 1; k > 0; --k) std::swap(order[k], order[rng.uniform_below(static_cast<std::uint32_t>(k + 1))]);
}

// A jitter within a stratum from 16 random bits: 1/65536 of a stratum is far finer than any
// texel or direction needs, and one 32-bit draw serves both coordinates.
constexpr float kHalfBits = 0x1p-16f;

// The vectorised loop: no calls and no branches. A free function with restrict pointers only
// (inside the member function GCC 12 did not vectorise it).
VICINITY_X86_64_V3_CLONES void rays_from_numbers(int count, float i, float j, float inv_res, const float* __restrict su,
                                                 const float* __restrict sv, const float* __restrict r1,
                                                 const float* __restrict r2, Vec3f centre, float lift, float base,
                                                 float slope, Vec3f up, float* __restrict ox, float* __restrict oy,
                                                 float* __restrict oz, float* __restrict dx, float* __restrict dy,
                                                 float* __restrict dz, float* __restrict luminance) {
  for (int k = 0; k < count; ++k) {
    const Vec3f n = direction_of_uv_fast((i + su[k]) * inv_res, (j + sv[k]) * inv_res);
    Vec3f t, b;
    orthonormal_basis(n, t, b);
    const Vec3f d = cosine_direction(n, t, b, r1[k], r2[k]);
    ox[k] = centre.x + n.x * lift, oy[k] = centre.y + n.y * lift, oz[k] = centre.z + n.z * lift;
    dx[k] = d.x, dy[k] = d.y, dz[k] = d.z;
    luminance[k] = base + slope * dot(d, up);
  }
}

}  // namespace

TexelRays::TexelRays(int capacity) {
  VICINITY_CHECK_LT(0, capacity);
  const auto n = static_cast<std::size_t>(capacity);
  for (std::vector<float>* v : {&ox, &oy, &oz, &dx, &dy, &dz, &luminance, &position_u_, &position_v_, &direction_u_, &direction_v_})
    v->resize(n);
  position_stratum_.resize(n);
  direction_stratum_.resize(n);
}

namespace {
int strata_of(int count) {
  const int root = static_cast<int>(std::lround(std::sqrt(static_cast<double>(count))));
  return root * root == count ? root : 0;
}
}  // namespace

std::uint64_t TexelRays::draws(int count, bool shuffle_positions) {
  const auto n = static_cast<std::uint64_t>(count);
  const std::uint64_t shuffles = (shuffle_positions ? 2 : 1) * (n > 0 ? n - 1 : 0);
  return shuffles + n * (strata_of(count) == 0 ? 4 : 2);
}

void TexelRays::generate(int i, int j, int res, int count, Rng& rng, const Background& background, bool shuffle_positions) {
  VICINITY_CHECK_LE(count, capacity());
  count_ = count;
  const int strata = strata_of(count);

  // 1. Random numbers, in a fixed order from the particle's stream (draws() of them).
  shuffle(direction_stratum_.data(), count, rng);
  if (shuffle_positions) shuffle(position_stratum_.data(), count, rng);
  for (int k = 0; k < count; ++k) {
    if (strata == 0) {
      position_u_[k] = rng.uniform_float(), position_v_[k] = rng.uniform_float();
      direction_u_[k] = rng.uniform_float(), direction_v_[k] = rng.uniform_float();
      continue;
    }
    const int p = shuffle_positions ? position_stratum_[k] : k, q = direction_stratum_[k];
    const float inv = 1.f / static_cast<float>(strata);
    const std::uint32_t pa = rng.next_u32(), da = rng.next_u32();
    position_u_[k] = (static_cast<float>(p % strata) + (static_cast<float>(pa & 0xFFFFu) + 0.5f) * kHalfBits) * inv;
    position_v_[k] = (static_cast<float>(p / strata) + (static_cast<float>(pa >> 16) + 0.5f) * kHalfBits) * inv;
    direction_u_[k] = (static_cast<float>(q % strata) + (static_cast<float>(da & 0xFFFFu) + 0.5f) * kHalfBits) * inv;
    direction_v_[k] = (static_cast<float>(q / strata) + (static_cast<float>(da >> 16) + 0.5f) * kHalfBits) * inv;
  }

  // 2. Rays from them. The background as base + slope * dot(d, up): a uniform one has no slope.
  const float base = background.sky ? 0.5f * (background.top + background.bottom) : background.uniform;
  const float slope = background.sky ? 0.5f * (background.top - background.bottom) : 0.f;
  rays_from_numbers(count, static_cast<float>(i), static_cast<float>(j), 1.f / static_cast<float>(res), position_u_.data(),
                    position_v_.data(), direction_u_.data(), direction_v_.data(), centre_, lift_, base, slope,
                    Vec3f(normalize(background.up)), ox.data(), oy.data(), oz.data(), dx.data(), dy.data(), dz.data(),
                    luminance.data());
}

}  // namespace vicinity
