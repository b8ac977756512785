// bake_to_file(): a bake streamed into a texture file (textures/TextureFile.h), the one code path
// the CLI (`vicinity bake`) and the job queue (jobs/JobRunner) share, so a job's file is the same
// bit for bit as the CLI's for the same scene, crop and settings.
#pragma once

#include <string>

#include "bake/Baker.h"
#include "scene/Crop.h"
#include "textures/TextureFile.h"

namespace vicinity {

// The header a bake of `bvh` (built over `crop` of its scene) with `settings` writes.
TextureFileInfo bake_file_info(const SphereBvh& bvh, const Crop& crop, const BakeSettings& settings);

// Bakes on the calling thread's TBB arena and writes `path` atomically (nothing appears under
// `path` unless the bake completes; a cancelled or failed bake leaves no file, temporary or final).
// Sets progress.particles_total first. Throws InputError for invalid settings or I/O errors.
BakeResult bake_to_file(const SphereBvh& bvh, const Crop& crop, const BakeSettings& settings, BakeProgress& progress,
                        const std::string& path);

}  // namespace vicinity
