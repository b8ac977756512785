// The column layouts of a LAMMPS data file's Atoms section, per atom style (read_data's
// documentation), and how a style is chosen: the "Atoms # style" comment, else --atom-style, else
// the column count where only one style fits it. Each line may add three image flags.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace vicinity {

struct AtomStyle {
  std::string_view name;
  std::vector<std::string_view> columns;  // field names: id, mol, type, q, diameter, density, x, y, z, ...
  int column(std::string_view field) const;  // index, or -1
};

std::span<const AtomStyle> supported_atom_styles();
const AtomStyle* find_atom_style(std::string_view name);
std::string supported_atom_style_names();  // "atomic, charge, ..." for messages

// The styles whose layout has `count` columns, with or without the three image flags.
std::vector<const AtomStyle*> atom_styles_with_column_count(std::size_t count);

}  // namespace vicinity
