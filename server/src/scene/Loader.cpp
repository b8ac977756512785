#include "scene/Loader.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "base/InputError.h"
#include "scene/Fields.h"
#include "scene/FormatLoaders.h"

namespace vicinity {

std::optional<Format> format_from_name(std::string_view name) {
  if (iequals(name, "csv")) return Format::Csv;
  if (iequals(name, "ply")) return Format::Ply;
  if (iequals(name, "lammps") || iequals(name, "lammpstrj") || iequals(name, "dump")) return Format::Lammps;
  if (iequals(name, "lammps-data") || iequals(name, "data") || iequals(name, "lmp")) return Format::LammpsData;
  if (iequals(name, "xyz") || iequals(name, "extxyz")) return Format::Xyz;
  if (iequals(name, "gro")) return Format::Gro;
  if (iequals(name, "pdb") || iequals(name, "ent")) return Format::Pdb;
  if (iequals(name, "mmcif") || iequals(name, "cif")) return Format::Mmcif;
  return std::nullopt;
}

std::string_view format_name(Format format) {
  switch (format) {
    case Format::Auto: return "auto";
    case Format::Csv: return "csv";
    case Format::Ply: return "ply";
    case Format::Lammps: return "lammps";
    case Format::LammpsData: return "lammps-data";
    case Format::Xyz: return "xyz";
    case Format::Gro: return "gro";
    case Format::Pdb: return "pdb";
    case Format::Mmcif: return "mmcif";
  }
  return "?";
}

Format detect_format(const std::string& path) {
  const std::filesystem::path p(path);
  std::string ext = p.extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  std::ifstream in(path, std::ios::binary);
  char head[256] = {};
  in.read(head, sizeof head);
  const std::string_view start(head, static_cast<std::size_t>(in.gcount()));
  const bool dump_content = start.substr(0, 5) == "ITEM:";
  if (iequals(ext, "txt")) return Format::Csv;
  if (auto f = format_from_name(ext)) {
    // ".data" is also a common name for dumps: their first line tells them apart.
    return *f == Format::LammpsData && dump_content ? Format::Lammps : *f;
  }
  if (p.filename().string().rfind("dump.", 0) == 0) return Format::Lammps;
  if (p.filename().string().rfind("data.", 0) == 0) return dump_content ? Format::Lammps : Format::LammpsData;  // data.peptide
  if (start.substr(0, 4) == "ply\n" || start.substr(0, 5) == "ply\r\n") return Format::Ply;
  if (dump_content) return Format::Lammps;
  if (start.substr(0, start.find('\n')).find("LAMMPS data file") != std::string_view::npos) return Format::LammpsData;
  throw InputError(path + ": cannot tell the format from the name; use --format csv|ply|lammps|lammps-data|xyz|gro|pdb|mmcif");
}

Scene load_scene(const std::string& path, const LoadOptions& options) {
  if (options.radius && !(std::isfinite(*options.radius) && *options.radius > 0))
    throw InputError("--radius must be a positive number");
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such file");
  const Format format = options.format == Format::Auto ? detect_format(path) : options.format;
  if (options.model && format != Format::Gro && format != Format::Pdb && format != Format::Mmcif)
    throw InputError(path + ": --model applies to .gro, PDB and mmCIF files (LAMMPS dumps take --timestep)");
  switch (format) {
    case Format::Csv: return load_csv(path, options);
    case Format::Ply: return load_ply(path, options);
    case Format::Lammps: return load_lammps_dump(path, options);
    case Format::LammpsData: return load_lammps_data(path, options);
    case Format::Xyz: return load_xyz(path, options);
    case Format::Gro: return load_gro(path, options);
    case Format::Pdb:
    case Format::Mmcif: return load_pdb(path, options, format);
    case Format::Auto: break;
  }
  throw InputError(path + ": unknown format");
}

}  // namespace vicinity
