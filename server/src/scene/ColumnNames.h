// Which named column plays which role (position, radius, attribute), shared by the loaders whose
// files name their columns (CSV headers, PLY properties, LAMMPS ATOMS lines, extended XYZ).
#pragma once

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vicinity {

// Index of the first column matching one of `aliases` (case-insensitive), or -1.
int find_column(const std::vector<std::string>& names, std::initializer_list<std::string_view> aliases);

struct RadiusColumn {
  int index = -1;
  bool is_diameter = false;  // values are halved
};
// "radius" / "r" / "rad", else "diameter" / "diam".
RadiusColumn find_radius_column(const std::vector<std::string>& names);

// The first name that occurs twice, if any (an ambiguous file is rejected, not guessed at).
std::optional<std::string> duplicate_name(const std::vector<std::string>& names);

}  // namespace vicinity
