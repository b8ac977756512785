// RadiusTable: the radii a user gives per element or atom type (--radius-table FILE), for the
// formats that otherwise take van der Waals radii (XYZ, LAMMPS data, .gro, PDB/mmCIF). The file
// has one "KEY RADIUS" per line ('#' starts a comment): KEY is an element symbol (matched
// ignoring case: "C", "Cl"), a LAMMPS type number or label, or any other label a loader looks
// up. Radii are in the file's length unit (nm for .gro).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace vicinity {

class RadiusTable {
 public:
  RadiusTable() = default;
  // Throws InputError naming the file, line and field for anything but "KEY RADIUS" lines with
  // a positive finite radius, and for a key given twice.
  static RadiusTable load(const std::string& path);

  bool empty() const { return entries_.empty(); }
  // The radius of `key`: an exact match first, else one ignoring case.
  std::optional<double> find(std::string_view key) const;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::vector<std::pair<std::string, double>> entries_;
};

}  // namespace vicinity
