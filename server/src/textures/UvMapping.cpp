// UvMapping is header-only (templates for the float render path and the double bake path); this
// file instantiates both so a mistake in either shows up when the library builds.
#include "textures/UvMapping.h"

namespace vicinity {
template Uv<float> uv_of_direction(const Vec3<float>&);
template Uv<double> uv_of_direction(const Vec3<double>&);
template Vec3<float> direction_of_uv(float, float);
template Vec3<double> direction_of_uv(double, double);
}  // namespace vicinity
