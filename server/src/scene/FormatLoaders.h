// The loader of each file format, one file each; load_scene() (Loader.h) chooses among them.
// Each streams its file once into a SceneBuilder and throws InputError naming file, line or
// byte offset and field on bad input.
#pragma once

#include <string>

#include "scene/LoadOptions.h"
#include "scene/Scene.h"

namespace vicinity {

Scene load_csv(const std::string& path, const LoadOptions& options);
Scene load_ply(const std::string& path, const LoadOptions& options);
Scene load_lammps_dump(const std::string& path, const LoadOptions& options);
Scene load_lammps_data(const std::string& path, const LoadOptions& options);
Scene load_xyz(const std::string& path, const LoadOptions& options);
Scene load_gro(const std::string& path, const LoadOptions& options);
// PDB or mmCIF (format Pdb / Mmcif; Auto: by the extension, .cif / .mmcif being mmCIF).
Scene load_pdb(const std::string& path, const LoadOptions& options, Format format);

}  // namespace vicinity
