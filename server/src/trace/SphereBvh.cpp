#include "trace/SphereBvh.h"

#include <algorithm>
#include <chrono>
#include <string>

#include "trace/HiddenSpheres.h"

namespace vicinity {

SphereBvh::SphereBvh(EmbreeDevice& device, const Scene& scene, CropSelection selection, HiddenSurfaces hidden)
    : source_(&scene), selection_(std::move(selection)) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = selection_.size();
  // Embree reads vertex buffers 16 bytes at a time and asks for padding after the last one.
  spheres_.resize(4 * (n + 1), 0.f);
  double radius_sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t p = selection_[i];
    const Vec3f c = scene.local_position(p);
    const float r = scene.radius(p);
    float* s = &spheres_[4 * i];
    s[0] = c.x, s[1] = c.y, s[2] = c.z, s[3] = r;
    bounds_.extend(c - Vec3f(r, r, r));
    bounds_.extend(c + Vec3f(r, r, r));
    radius_sum += r;
  }
  mean_radius_ = n ? radius_sum / static_cast<double>(n) : 0.0;

  const std::int64_t bytes_before = device.allocated_bytes();
  scene_ = build_scene(device, spheres_, n, "the sphere BVH");
  if (hidden == HiddenSurfaces::kLeaveOut) build_surface(device);
  stats_.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  stats_.bvh_bytes = device.allocated_bytes() - bytes_before;
  stats_.buffer_bytes = spheres_.size() * sizeof(float) + (selection_.selects_all() ? 0 : n * sizeof(std::uint32_t)) +
                        surface_spheres_.size() * sizeof(float) + surface_primitives_.size() * sizeof(std::uint32_t);
}

SphereBvh::OwnedScene SphereBvh::build_scene(EmbreeDevice& device, const std::vector<float>& spheres, std::size_t n,
                                             const char* what) {
  OwnedScene scene(rtcNewScene(device.handle()));
  device.check(("creating " + std::string(what) + "'s scene").c_str());
  rtcSetSceneBuildQuality(scene.get(), RTC_BUILD_QUALITY_MEDIUM);  // HIGH builds the same BVH for spheres
  if (n > 0) {
    RTCGeometry geometry = rtcNewGeometry(device.handle(), RTC_GEOMETRY_TYPE_SPHERE_POINT);
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, spheres.data(), 0,
                               4 * sizeof(float), n);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene.get(), geometry);
    rtcReleaseGeometry(geometry);  // the scene holds it now
  }
  rtcCommitScene(scene.get());
  device.check(("building " + std::string(what)).c_str());
  return scene;
}

void SphereBvh::build_surface(EmbreeDevice& device) {
  const std::size_t n = selection_.size();
  const std::vector<std::uint8_t> hidden = find_hidden_spheres(std::span(spheres_).first(4 * n), n);
  stats_.hidden = static_cast<std::size_t>(std::count(hidden.begin(), hidden.end(), std::uint8_t{1}));
  if (stats_.hidden == 0) return;  // the whole scene is the surface
  const std::size_t kept = n - stats_.hidden;
  surface_spheres_.assign(4 * (kept + 1), 0.f);
  surface_primitives_.reserve(kept);
  for (std::size_t i = 0; i < n; ++i) {
    if (hidden[i]) continue;
    std::copy_n(&spheres_[4 * i], 4, &surface_spheres_[4 * surface_primitives_.size()]);
    surface_primitives_.push_back(static_cast<std::uint32_t>(i));
  }
  surface_ = build_scene(device, surface_spheres_, kept, "the surface BVH");
}

bool SphereBvh::inside_any(const Vec3f& point) const {
  const std::size_t n = selection_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const float* s = &spheres_[4 * i];
    const float dx = point.x - s[0], dy = point.y - s[1], dz = point.z - s[2];
    if (dx * dx + dy * dy + dz * dz <= s[3] * s[3]) return true;
  }
  return false;
}

}  // namespace vicinity
