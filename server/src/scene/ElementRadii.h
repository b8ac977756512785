// Van der Waals radii by chemical element, for formats that name elements but give no radius
// (XYZ). Values in Angstrom: Bondi (1964) where it has one, completed for the main-group elements
// by Mantina et al. (2009), the tables molecular viewers (Jmol, VMD, PyMOL) build on. Elements
// without a published van der Waals radius in those tables (most transition metals) are absent:
// the loader then asks for --radius rather than guess.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace vicinity {

// `element` is a symbol ("C", "cl", "Cl") or an atomic number ("6").
std::optional<double> van_der_waals_radius(std::string_view element);

// The element of an atom name from a format without an element column (.gro), as molecular
// viewers guess it: an ion whose residue is named like the atom (NA/NA, CL/CL, CA/CA) is that
// element; otherwise the first letter of the name, leading digits skipped ("1HB" is H), when it
// is H, C, N, O, S or P (so a protein's "CA" is an alpha carbon, not calcium). "X" otherwise.
std::string guess_element_from_atom_name(std::string_view atom_name, std::string_view residue_name);

}  // namespace vicinity
