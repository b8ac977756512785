// Chemical elements by atomic mass, for formats that give masses but no elements (LAMMPS data
// files' Masses section). Standard atomic weights (IUPAC 2021, abridged), in g/mol.
#pragma once

#include <optional>
#include <string_view>

namespace vicinity {

struct ElementByMass {
  std::string_view symbol;
  double standard_mass;
};

// The element whose standard atomic weight is nearest `mass`, when within 0.5% of it (so a
// Lennard-Jones mass of 1.0 is not taken for hydrogen, 1.008); nullopt otherwise. A guess:
// united-atom CH2 (14.027) reads as N (14.007).
std::optional<ElementByMass> element_from_mass(double mass);

}  // namespace vicinity
