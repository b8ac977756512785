// LoadOptions: what a user can tell a loader (the CLI's --format, --radius, --timestep, ...).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "math/Vec3.h"

namespace vicinity {

enum class Format { Auto, Csv, Ply, Lammps, LammpsData, Xyz, Gro, Pdb, Mmcif };

// Where one step of a series begins inside its file (scene/Series.h): the loader parses from
// `offset` and stops after that step. `line_before` is the number of the line before `offset`,
// so messages number lines as in the whole file.
struct StepStart {
  std::uint64_t offset = 0;
  std::uint64_t line_before = 0;
  std::uint64_t index = 0;  // the step's index in its series, for notes and messages
};

// Particle ids are 32-bit source indices, so no scene can hold more than this.
inline constexpr std::uint64_t kMaxParticleLimit = 0xFFFFFFFFull;

struct LoadOptions {
  Format format = Format::Auto;
  std::optional<double> radius;           // overrides radii in the file, and the estimate
  std::optional<std::int64_t> timestep;   // LAMMPS dump: the ITEM: TIMESTEP value; .gro: the title's step=
  std::optional<std::int64_t> model;      // .gro: the frame to load, counted from 1; PDB / mmCIF: the MODEL serial
  std::string atom_style;                 // LAMMPS data: the Atoms style when the file does not say
  std::string radius_table;               // --radius-table FILE: radii by element or type, before van der Waals radii
  bool unwrap = false;                    // LAMMPS: add image flags (ix iy iz) times the box to positions
  bool drop_invalid = false;              // drop (and count) records with NaN/Inf/<=0 instead of failing
  bool keep_duplicates = false;           // trace and bake exact duplicates too (scene/Duplicates.h)
  std::uint64_t max_particles = kMaxParticleLimit;
  // The frame positions are stored in (Scene::origin()), instead of the bounds' centre: two
  // steps loaded in one frame keep bit for bit the same floats for a particle that did not move
  // (each position is rounded once, from the file's value minus this origin).
  std::optional<Vec3d> origin;
  std::optional<StepStart> step_start;    // LAMMPS dump / XYZ: parse the one step that begins there
};

// "csv", "ply", "lammps", "lammps-data", "xyz", "gro", "pdb", "mmcif" (case-insensitive); nullopt for anything else.
std::optional<Format> format_from_name(std::string_view name);
std::string_view format_name(Format format);

}  // namespace vicinity
