#include "app/LoadArgs.h"

namespace vicinity {

const std::vector<OptionSpec>& load_option_specs() {
  static const std::vector<OptionSpec> specs = {
      {"format", true, "csv | ply | lammps | lammps-data | xyz | gro | pdb | mmcif (default: from the file name)"},
      {"radius", true, "radius of every particle (overrides the file; default: file, else estimated)"},
      {"timestep", true, "LAMMPS dump: load the block whose ITEM: TIMESTEP is this; .gro: the frame whose title says step= this (default: the first)"},
      {"model", true, ".gro: load the K-th frame, counted from 1; PDB / mmCIF: the MODEL numbered K (default: the first)"},
      {"atom-style", true, "LAMMPS data: the Atoms style (atomic, charge, molecular, bond, angle, full, sphere, dipole) when the file does not name it"},
      {"radius-table", true, "FILE of 'KEY RADIUS' lines: radii by element or atom type (XYZ, LAMMPS data, .gro, PDB/mmCIF), before van der Waals radii"},
      {"unwrap", false, "LAMMPS: unwrap positions by the image flags (ix iy iz) and the box"},
      {"drop-invalid", false, "drop and count particles with NaN/Inf position or bad radius instead of failing"},
      {"keep-duplicates", false, "trace and bake particles whose centre and radius repeat an earlier one's (default: once, as the first)"},
      {"max-particles", true, "refuse files with more particles than this"},
  };
  return specs;
}

LoadOptions load_options_from(const Args& args) {
  LoadOptions options;
  if (const auto f = args.value("format")) {
    const auto format = format_from_name(*f);
    if (!format) throw UsageError("--format must be csv, ply, lammps, lammps-data, xyz, gro, pdb or mmcif, got '" + *f + "'");
    options.format = *format;
  }
  options.radius = args.number("radius");
  if (options.radius && !(*options.radius > 0)) throw UsageError("--radius must be positive");
  options.timestep = args.integer("timestep");
  options.model = args.integer("model");
  if (const auto style = args.value("atom-style")) options.atom_style = *style;
  options.unwrap = args.flag("unwrap");
  if (const auto table = args.value("radius-table")) options.radius_table = *table;
  options.drop_invalid = args.flag("drop-invalid");
  options.keep_duplicates = args.flag("keep-duplicates");
  if (const auto m = args.integer("max-particles")) {
    if (*m < 1 || static_cast<std::uint64_t>(*m) > kMaxParticleLimit)
      throw UsageError("--max-particles must be between 1 and " + std::to_string(kMaxParticleLimit));
    options.max_particles = static_cast<std::uint64_t>(*m);
  }
  return options;
}

}  // namespace vicinity
