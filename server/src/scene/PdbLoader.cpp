// PDB and PDBx/mmCIF through gemmi (Debian's gemmi-dev, header-only), not a parser of our own:
// the formats' corner cases (continuation records, hybrid-36 serials, CIF loops and quoting)
// are gemmi's. Unlike the other loaders this one does not stream: gemmi reads the whole file
// into its Structure (macromolecular files are megabytes, not gigabytes), and the chosen model
// is then copied into the SceneBuilder.
//
// Loaded: ATOM and HETATM records of the first MODEL (or --model K, the MODEL serial), the first
// alternative location of each atom (gemmi's remove_alternative_conformations), positions in
// Angstrom, the CRYST1 / _cell box. Attributes: occupancy, b_factor, resseq, charge, hetatm
// (1 for HETATM) and the categorical element, resname, chain and name. Radii are the elements'
// van der Waals radii; an atom without an element column gets one guessed from its name.
#include <gemmi/mmread.hpp>
#include <gemmi/modify.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "base/InputError.h"
#include "scene/ElementRadii.h"
#include "scene/RadiusTable.h"
#include "scene/FormatLoaders.h"
#include "scene/SceneBuilder.h"

namespace vicinity {

namespace {

bool is_cif(const std::string& path) {
  const std::size_t dot = path.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  return ext == "cif" || ext == "mmcif" || ext == "CIF";
}

gemmi::Structure read(const std::string& path, Format format) {
  try {
    const bool cif = format == Format::Mmcif || (format != Format::Pdb && is_cif(path));
    return gemmi::read_structure_file(path, cif ? gemmi::CoorFormat::Mmcif : gemmi::CoorFormat::Pdb);
  } catch (const std::exception& e) {
    // gemmi's messages name the line where it has one ("Problem in line 12: ...").
    throw InputError(path + ": " + e.what());
  }
}

}  // namespace

Scene load_pdb(const std::string& path, const LoadOptions& options, Format format) {
  if (options.timestep) throw InputError(path + ": --timestep applies to LAMMPS dumps and .gro files; PDB files take --model K");
  const RadiusTable table = options.radius_table.empty() ? RadiusTable() : RadiusTable::load(options.radius_table);
  gemmi::Structure st = read(path, format);
  if (st.models.empty()) throw InputError(path + ": no ATOM or HETATM records");
  std::size_t chosen = 0;
  if (options.model) {
    const std::string wanted = std::to_string(*options.model);
    std::string names;
    chosen = st.models.size();
    for (std::size_t i = 0; i < st.models.size(); ++i) {
      if (st.models[i].name == wanted) chosen = i;
      if (i < 20) names += (i ? ", " : "") + st.models[i].name;
    }
    if (st.models.size() > 20) names += ", ... (" + std::to_string(st.models.size()) + " in all)";
    if (chosen == st.models.size()) throw InputError(path + ": no model " + wanted + "; the file has models " + names);
  }
  gemmi::Model& model = st.models[chosen];
  std::size_t with_altlocs = 0;
  for (const gemmi::Chain& chain : model.chains)
    for (const gemmi::Residue& residue : chain.residues)
      for (const gemmi::Atom& atom : residue.atoms) with_altlocs += atom.altloc != '\0';
  gemmi::remove_alternative_conformations(model);

  ColumnLayout layout;
  layout.has_radius = !options.radius;
  layout.radius_field = "element";
  layout.attribute_names = {"occupancy", "b_factor", "resseq", "charge", "hetatm", "element", "resname", "chain", "name"};
  layout.categorical = {false, false, false, false, false, true, true, true, true};
  const bool cif = format == Format::Mmcif || (format != Format::Pdb && is_cif(path));
  SceneBuilder builder(path, std::string(cif ? "mmcif" : "pdb") + " (model " + model.name + ")", options, layout);
  std::size_t count = 0;
  for (const gemmi::Chain& chain : model.chains)
    for (const gemmi::Residue& residue : chain.residues) count += residue.atoms.size();
  if (count == 0) throw InputError(path + ": no ATOM or HETATM records" + (st.models.size() > 1 ? " in model " + model.name : ""));
  builder.declare_count(count, count, RecordRef::line(1));
  builder.add_note("model " + model.name + " of " + std::to_string(st.models.size()) +
                   (options.model || st.models.size() == 1 ? "" : " (the first; --model K loads another)"));
  if (with_altlocs > 0)
    builder.add_note("alternative locations: the first of each atom kept (" + std::to_string(with_altlocs) +
                     " records had an altloc)");

  std::string missing_radius;
  std::size_t guessed = 0;
  float values[9];
  std::uint64_t record = 0;
  for (const gemmi::Chain& chain : model.chains)
    for (const gemmi::Residue& residue : chain.residues)
      for (const gemmi::Atom& atom : residue.atoms) {
        // gemmi keeps no line numbers: the builder's errors (a label overflow) count atoms instead.
        const RecordRef where = RecordRef::line(++record);
        std::string element = atom.element == gemmi::El::X ? "" : std::string(atom.element.name());
        if (element.empty()) {
          element = guess_element_from_atom_name(atom.name, residue.name);
          ++guessed;
        }
        values[0] = atom.occ;
        values[1] = atom.b_iso;
        values[2] = residue.seqid.num.has_value() ? static_cast<float>(residue.seqid.num.value) : std::nanf("");
        values[3] = static_cast<float>(atom.charge);
        values[4] = residue.het_flag == 'H' ? 1.f : 0.f;
        values[5] = builder.label(5, element, where);
        values[6] = builder.label(6, residue.name, where);
        values[7] = builder.label(7, chain.name, where);
        values[8] = builder.label(8, atom.name, where);
        double r = 1.0;  // placeholder where no radius is known (see the end)
        if (!options.radius) {
          if (const auto given = table.find(element)) r = *given;
          else if (const auto vdw = van_der_waals_radius(element)) r = *vdw;
          else if (missing_radius.empty())
            missing_radius = "'" + atom.name + "' (" + element + ", residue " + residue.name + " " + residue.seqid.str() + ")";
        }
        const double p[3] = {atom.pos.x, atom.pos.y, atom.pos.z};
        builder.add(p, r, values, where);
      }
  if (st.cell.is_crystal()) {
    const gemmi::Mat33& m = st.cell.orth.mat;  // columns: the cell vectors
    builder.set_box({{0, 0, 0}, {m[0][0], m[1][0], m[2][0]}, {m[0][1], m[1][1], m[2][1]}, {m[0][2], m[1][2], m[2][2]}});
  }
  if (guessed > 0)
    builder.add_note(std::to_string(guessed) + " atom(s) without an element column: element guessed from the atom name");
  if (!options.radius && !missing_radius.empty()) {
    builder.add_note("no van der Waals radius for atom " + missing_radius +
                     ": one radius estimated for every atom (give one with --radius)");
    return std::move(builder).finish_estimating_radius();
  }
  if (!options.radius)
    builder.add_note((table.empty() ? std::string() : "radii from " + table.path() + ", else ") +
                     "the van der Waals radius of each element (Bondi 1964, Mantina 2009), in Angstrom");
  return std::move(builder).finish();
}

}  // namespace vicinity
