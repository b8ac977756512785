#include "bake/BakeToFile.h"

#include "base/InputError.h"
#include "scene/SceneHash.h"

namespace vicinity {

TextureFileInfo bake_file_info(const SphereBvh& bvh, const Crop& crop, const BakeSettings& settings) {
  const Scene& scene = bvh.scene();
  TextureFileInfo info;
  info.particles = bvh.size();
  info.resolution = settings.resolution;
  info.samples = settings.samples;
  info.seed = settings.seed;
  info.gamma = settings.gamma;
  info.background = settings.background.describe();
  info.scene_hash = geometry_hash(scene);
  info.crop = describe(crop);
  if (settings.light) {
    TextureFileInfo::Light light;
    const Vec3d d = normalize(settings.light->direction);
    light.direction = {static_cast<float>(d.x), static_cast<float>(d.y), static_cast<float>(d.z)};
    light.intensity = settings.light->intensity;
    info.light = light;
  }
  info.extra = {{"source", scene.source()},
                {"max_distance", settings.max_distance ? std::to_string(*settings.max_distance) : "none"},
                {"inside", settings.inside_test == InsideTest::exact        ? "exact (sphere grid)"
                           : settings.inside_test == InsideTest::back_faces ? "back faces >= " + std::to_string(settings.back_face_fraction)
                                                                            : "off"},
                {"hidden_probe", std::to_string(settings.hidden_probe)}};
  return info;
}

BakeResult bake_to_file(const SphereBvh& bvh, const Crop& crop, const BakeSettings& settings, BakeProgress& progress,
                        const std::string& path) {
  if (const std::string problem = settings.validate(); !problem.empty()) throw InputError("bake: " + problem);
  progress.particles_total = bvh.size();
  TextureFileWriter writer(path, bake_file_info(bvh, crop, settings));
  const BakeResult result = bake(bvh, settings, progress,
                                 [&](std::uint64_t, std::size_t, std::span<const float> ao, std::span<const std::uint8_t> inside,
                                     std::span<const float> light) { writer.append(ao, inside, light); });
  if (!result.cancelled) writer.commit();  // else the writer's destructor removes its temporaries
  return result;
}

}  // namespace vicinity
