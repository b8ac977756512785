// load_scene: reads a particle file into a Scene, choosing the loader by options.format or,
// by default, by the file's extension (then by its first bytes).
//   .csv .txt                      CSV with a header row
//   .ply                           PLY (ascii, binary little or big endian)
//   .lammpstrj .dump .lammps dump.* LAMMPS text dump
//   .data .lmp data.*               LAMMPS data file (write_data)
//   .xyz .extxyz                    XYZ / extended XYZ
//   .gro                            GROMACS .gro
//   .pdb .ent / .cif .mmcif         PDB / PDBx/mmCIF (through gemmi)
// Throws InputError (naming file, line or byte, field) for anything it cannot load.
#pragma once

#include <string>

#include "scene/LoadOptions.h"
#include "scene/Scene.h"

namespace vicinity {

Scene load_scene(const std::string& path, const LoadOptions& options = {});
Format detect_format(const std::string& path);  // throws InputError when it cannot tell

}  // namespace vicinity
