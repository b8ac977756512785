// Writing scenes back out (generators' output, conversions, test fixtures), atomically: a reader
// never sees a half-written file. Positions are written absolute; they are double precision when
// the scene is far from the origin relative to its size (float32 would lose the digits that the
// Scene kept), float32 otherwise. Radii are always written per particle, so files are
// self-describing; the loader folds a constant radius column back into one global radius.
#pragma once

#include <string>

#include "scene/Scene.h"

namespace vicinity {

enum class PlyEncoding { Ascii, BinaryLittleEndian, BinaryBigEndian };

void write_ply(const Scene& scene, const std::string& path, PlyEncoding encoding = PlyEncoding::BinaryLittleEndian);
void write_csv(const Scene& scene, const std::string& path);
// By extension: .ply (binary little endian) or .csv. Throws InputError for anything else.
void write_scene(const Scene& scene, const std::string& path);

}  // namespace vicinity
