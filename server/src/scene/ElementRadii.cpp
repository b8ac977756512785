#include "scene/ElementRadii.h"

#include "scene/Fields.h"

namespace vicinity {

namespace {

struct ElementRadius {
  const char* symbol;
  int number;
  double radius;  // Angstrom
};

// Bondi 1964 (B) and Mantina et al. 2009 (M, for main-group elements Bondi lacks).
constexpr ElementRadius kRadii[] = {
    {"H", 1, 1.20},   {"He", 2, 1.40},  {"Li", 3, 1.82},  {"Be", 4, 1.53},  {"B", 5, 1.92},   {"C", 6, 1.70},
    {"N", 7, 1.55},   {"O", 8, 1.52},   {"F", 9, 1.47},   {"Ne", 10, 1.54}, {"Na", 11, 2.27}, {"Mg", 12, 1.73},
    {"Al", 13, 1.84}, {"Si", 14, 2.10}, {"P", 15, 1.80},  {"S", 16, 1.80},  {"Cl", 17, 1.75}, {"Ar", 18, 1.88},
    {"K", 19, 2.75},  {"Ca", 20, 2.31}, {"Ni", 28, 1.63}, {"Cu", 29, 1.40}, {"Zn", 30, 1.39}, {"Ga", 31, 1.87},
    {"Ge", 32, 2.11}, {"As", 33, 1.85}, {"Se", 34, 1.90}, {"Br", 35, 1.85}, {"Kr", 36, 2.02}, {"Rb", 37, 3.03},
    {"Sr", 38, 2.49}, {"Pd", 46, 1.63}, {"Ag", 47, 1.72}, {"Cd", 48, 1.58}, {"In", 49, 1.93}, {"Sn", 50, 2.17},
    {"Sb", 51, 2.06}, {"Te", 52, 2.06}, {"I", 53, 1.98},  {"Xe", 54, 2.16}, {"Cs", 55, 3.43}, {"Ba", 56, 2.68},
    {"Pt", 78, 1.75}, {"Au", 79, 1.66}, {"Hg", 80, 1.55}, {"Tl", 81, 1.96}, {"Pb", 82, 2.02}, {"Bi", 83, 2.07},
    {"Po", 84, 1.97}, {"At", 85, 2.02}, {"Rn", 86, 2.20}, {"Fr", 87, 3.48}, {"Ra", 88, 2.83}, {"U", 92, 1.86},
};

}  // namespace

std::optional<double> van_der_waals_radius(std::string_view element) {
  element = trim(element);
  std::int64_t number = 0;
  const bool numeric = parse_integer(element, number);
  for (const ElementRadius& e : kRadii)
    if (numeric ? e.number == number : iequals(element, e.symbol)) return e.radius;
  return std::nullopt;
}

}  // namespace vicinity

namespace vicinity {

std::string guess_element_from_atom_name(std::string_view atom_name, std::string_view residue_name) {
  const auto upper = [](std::string_view in) {
    std::string out(trim(in));
    for (char& c : out)
      if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
    return out;
  };
  const std::string name = upper(atom_name), residue = upper(residue_name);
  if (!name.empty() && name == residue && name.size() <= 2 && name[0] >= 'A' && name[0] <= 'Z' && van_der_waals_radius(name)) {
    std::string symbol = name;
    if (symbol.size() == 2 && symbol[1] >= 'A' && symbol[1] <= 'Z') symbol[1] = static_cast<char>(symbol[1] - 'A' + 'a');
    return symbol;
  }
  std::size_t i = 0;
  while (i < name.size() && name[i] >= '0' && name[i] <= '9') ++i;
  if (i < name.size() && std::string_view("HCNOSP").find(name[i]) != std::string_view::npos) return std::string(1, name[i]);
  return "X";
}

}  // namespace vicinity
