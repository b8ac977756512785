// TexelRays: the rays of one texel, structure of arrays: origins jittered over the texel's (u, v)
// square on the sphere and lifted off it along the normal, cosine-distributed directions, and
// the background luminance each adds if it escapes.
//
// Generation is two loops. The first, scalar, draws the random numbers from the particle's
// stream (so the rays depend on (seed, particle id, texel) only). The second turns them into
// rays with no calls and no branches (FastTrig, Sampling.h), so it vectorises: on the bake's
// profile this loop replaced six libm sine/cosine calls per ray. One object per thread, sized
// once; nothing here allocates after construction.
#pragma once

#include <cstdint>
#include <vector>

#include "bake/BakeSettings.h"
#include "math/Rng.h"
#include "math/Vec3.h"

namespace vicinity {

class TexelRays {
 public:
  // `capacity`: the most rays one texel will ask for.
  explicit TexelRays(int capacity);

  // The sphere the rays leave: centre and radius in the BVH's frame, and the offset along the
  // normal (relative to the radius) that keeps a ray's origin off its own surface.
  void set_sphere(const Vec3f& centre, float radius, float offset = 1e-3f) {
    centre_ = centre;
    lift_ = radius * (1.f + offset);
  }

  // Draws `count` rays of texel (i, j) of a res x res texture. Positions and directions each
  // use a jittered pattern (strata x strata when count is a square, plain random otherwise),
  // the directions' strata shuffled against the positions'. With `shuffle_positions` ray k also
  // takes a random position stratum, so a prefix of the rays covers the texel evenly (adaptive
  // sampling may stop early).
  void generate(int i, int j, int res, int count, Rng& rng, const Background& background, bool shuffle_positions);

  // How many numbers generate() draws from the stream for `count` rays: a texel's rays start
  // at a known offset in its particle's stream (Rng::advance), whichever texels came before.
  static std::uint64_t draws(int count, bool shuffle_positions);

  float lift() const { return lift_; }  // distance of the origins from the centre
  const Vec3f& centre() const { return centre_; }
  int size() const { return count_; }
  int capacity() const { return static_cast<int>(ox.size()); }
  Vec3f origin(int k) const { return {ox[k], oy[k], oz[k]}; }
  Vec3f direction(int k) const { return {dx[k], dy[k], dz[k]}; }

  // The rays, valid for [0, size()).
  std::vector<float> ox, oy, oz, dx, dy, dz;  // origins (BVH frame), unit directions
  std::vector<float> luminance;               // the background seen along each direction

 private:
  Vec3f centre_;
  float lift_ = 1.f;
  int count_ = 0;
  std::vector<float> position_u_, position_v_, direction_u_, direction_v_;  // jittered numbers in [0, 1)
  std::vector<std::uint16_t> position_stratum_, direction_stratum_;
};

}  // namespace vicinity
