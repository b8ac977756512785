// Filling one lane of an Embree packet of 16 rays: the one place that knows every field a ray
// needs (tnear 0, time 0, all mask bits, no flags), shared by the renderer, the bake and the
// benchmarks' raw baselines.
#pragma once

#include <embree3/rtcore.h>

#include "math/Vec3.h"

namespace vicinity {

inline void set_ray(RTCRay16& packet, int lane, const Vec3f& origin, const Vec3f& direction, float tfar) {
  packet.org_x[lane] = origin.x;
  packet.org_y[lane] = origin.y;
  packet.org_z[lane] = origin.z;
  packet.dir_x[lane] = direction.x;
  packet.dir_y[lane] = direction.y;
  packet.dir_z[lane] = direction.z;
  packet.tnear[lane] = 0.f;
  packet.tfar[lane] = tfar;
  packet.time[lane] = 0.f;
  packet.mask[lane] = 0xFFFFFFFFu;
  packet.id[lane] = static_cast<unsigned>(lane);
  packet.flags[lane] = 0;
}

}  // namespace vicinity
