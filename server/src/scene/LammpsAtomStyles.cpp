#include "scene/LammpsAtomStyles.h"

namespace vicinity {

namespace {

const std::vector<AtomStyle>& styles() {
  static const std::vector<AtomStyle> table = {
      {"atomic", {"id", "type", "x", "y", "z"}},
      {"charge", {"id", "type", "q", "x", "y", "z"}},
      {"molecular", {"id", "mol", "type", "x", "y", "z"}},
      {"bond", {"id", "mol", "type", "x", "y", "z"}},
      {"angle", {"id", "mol", "type", "x", "y", "z"}},
      {"full", {"id", "mol", "type", "q", "x", "y", "z"}},
      {"sphere", {"id", "type", "diameter", "density", "x", "y", "z"}},
      {"dipole", {"id", "type", "q", "x", "y", "z", "mux", "muy", "muz"}},
  };
  return table;
}

}  // namespace

int AtomStyle::column(std::string_view field) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == field) return static_cast<int>(i);
  return -1;
}

std::span<const AtomStyle> supported_atom_styles() { return styles(); }

const AtomStyle* find_atom_style(std::string_view name) {
  for (const AtomStyle& s : styles())
    if (s.name == name) return &s;
  return nullptr;
}

std::string supported_atom_style_names() {
  std::string out;
  for (const AtomStyle& s : styles()) out += (out.empty() ? "" : ", ") + std::string(s.name);
  return out;
}

std::vector<const AtomStyle*> atom_styles_with_column_count(std::size_t count) {
  std::vector<const AtomStyle*> out;
  for (const AtomStyle& s : styles())
    if (s.columns.size() == count || s.columns.size() + 3 == count) out.push_back(&s);
  return out;
}

}  // namespace vicinity
