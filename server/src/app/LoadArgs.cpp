#include "app/LoadArgs.h"

#include <filesystem>

#include "base/InputError.h"
#include "scene/Loader.h"
#include "scene/Series.h"
#include "textures/LoadTextures.h"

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

const OptionSpec& step_option_spec() {
  static const OptionSpec spec{"step", true,
                               "load step K (0-based) of a series: a multi-step LAMMPS dump or XYZ file, a pattern 'run/frame_*.ply' "
                               "or a directory (default: the first; --timestep T picks the step by its value)"};
  return spec;
}

bool names_numbered_series(const std::string& source) {
  std::error_code ec;
  return std::filesystem::is_directory(source, ec) || (is_glob_pattern(source) && !std::filesystem::exists(source, ec));
}

std::size_t chosen_step(const SceneSeries& series, const Args& args) {
  const std::optional<std::int64_t> step = args.integer("step"), timestep = args.integer("timestep");
  if (step && timestep) throw UsageError("--step K and --timestep T both choose a step: give one");
  if (step && *step < 0) throw UsageError("--step must be 0 or more (steps are counted from 0)");
  if (!timestep) return step ? static_cast<std::size_t>(*step) : 0;
  const std::optional<std::size_t> found = series.find_timestep(*timestep);
  if (!found) throw InputError(series.source() + ": no step has timestep " + std::to_string(*timestep) + " (vicinity info lists the steps)");
  return *found;
}

Scene load_input_scene(const std::string& source, const Args& args) {
  const LoadOptions options = load_options_from(args);
  if (!args.integer("step") && !names_numbered_series(source)) return load_scene(source, options);
  SeriesOptions series_options;
  series_options.load = options;
  const SceneSeries series(source, series_options);
  return series.load_step(chosen_step(series, args)).scene;
}

TextureStorage texture_storage_from(const Args& args) {
  const std::string name = args.value("texture-storage").value_or(to_string(kDefaultTextureStorage));
  const std::optional<TextureStorage> storage = texture_storage_from_name(name);
  if (!storage) throw UsageError("--texture-storage must be full, compact or codebook, got '" + name + "'");
  return *storage;
}

}  // namespace vicinity
