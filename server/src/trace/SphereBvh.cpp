#include "trace/SphereBvh.h"

#include <chrono>

namespace vicinity {

SphereBvh::SphereBvh(EmbreeDevice& device, const Scene& scene, CropSelection selection)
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
  scene_.reset(rtcNewScene(device.handle()));
  device.check("creating the sphere BVH's scene");
  rtcSetSceneBuildQuality(scene_.get(), RTC_BUILD_QUALITY_MEDIUM);  // HIGH builds the same BVH for spheres
  if (n > 0) {
    RTCGeometry geometry = rtcNewGeometry(device.handle(), RTC_GEOMETRY_TYPE_SPHERE_POINT);
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, spheres_.data(), 0,
                               4 * sizeof(float), n);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene_.get(), geometry);
    rtcReleaseGeometry(geometry);  // the scene holds it now
  }
  rtcCommitScene(scene_.get());
  device.check("building the sphere BVH");
  stats_.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  stats_.bvh_bytes = device.allocated_bytes() - bytes_before;
  stats_.buffer_bytes = spheres_.size() * sizeof(float) + (selection_.selects_all() ? 0 : n * sizeof(std::uint32_t));
}

}  // namespace vicinity
