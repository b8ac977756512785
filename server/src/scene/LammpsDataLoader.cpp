// LAMMPS data file (what write_data writes and read_data reads): a title line, a header of
// counts and box bounds ("4000 atoms", "3 atom types", "0 16.8 xlo xhi", "0.5 0 0 xy xz yz"),
// then sections, each a name line ("Atoms # full"), a blank line and its records.
//
// Loaded: Atoms (the styles of LammpsAtomStyles.h; atom ids become particle ids, every column but
// x y z and diameter an attribute, image flags too when present and, with --unwrap, added to the
// positions through the box), Masses (an element guessed from each type's mass gives the van der
// Waals radius where the style has no diameter), Atom Type Labels (types written as labels) and
// the header's box. Every other section (Velocities, Bonds, Pair Coeffs, ...) is skipped up to the
// next known section name. When Masses comes after Atoms and is needed, Atoms is read in a second
// pass from its offset; otherwise the file is read once.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "base/InputError.h"
#include "scene/ElementMasses.h"
#include "scene/ElementRadii.h"
#include "scene/Fields.h"
#include "scene/FileReader.h"
#include "scene/FormatLoaders.h"
#include "scene/LammpsAtomStyles.h"
#include "scene/RadiusTable.h"
#include "scene/SceneBuilder.h"

namespace vicinity {

namespace {

constexpr std::string_view kSectionNames[] = {
    "Atoms", "Velocities", "Masses", "Ellipsoids", "Lines", "Triangles", "Bodies", "Bonds", "Angles",
    "Dihedrals", "Impropers", "Atom Type Labels", "Bond Type Labels", "Angle Type Labels",
    "Dihedral Type Labels", "Improper Type Labels", "Pair Coeffs", "PairIJ Coeffs", "Bond Coeffs",
    "Angle Coeffs", "Dihedral Coeffs", "Improper Coeffs", "BondBond Coeffs", "BondAngle Coeffs",
    "MiddleBondTorsion Coeffs", "EndBondTorsion Coeffs", "AngleTorsion Coeffs", "AngleAngleTorsion Coeffs",
    "BondBond13 Coeffs", "AngleAngle Coeffs"};

// A line without its "# comment", trimmed.
std::string_view content_of(std::string_view line) { return trim(line.substr(0, line.find('#'))); }

// The text after '#', trimmed ("" when there is none).
std::string_view comment_of(std::string_view line) {
  const std::size_t hash = line.find('#');
  return hash == std::string_view::npos ? std::string_view() : trim(line.substr(hash + 1));
}

// The words of `content` joined by single spaces, when it names a known section.
std::optional<std::string> section_name(std::string_view content) {
  if (content.empty() || !((content[0] >= 'A' && content[0] <= 'Z') || (content[0] >= 'a' && content[0] <= 'z')))
    return std::nullopt;
  std::vector<std::string_view> words;
  split_fields(content, ' ', words);
  std::string name;
  for (std::string_view w : words) name += (name.empty() ? "" : " ") + std::string(w);
  for (std::string_view known : kSectionNames)
    if (name == known) return name;
  return std::nullopt;
}

bool starts_like_a_name(std::string_view content) {
  return !content.empty() && ((content[0] >= 'A' && content[0] <= 'Z') || (content[0] >= 'a' && content[0] <= 'z'));
}

// "... units = real, ..." in write_data's title line.
std::string title_value(std::string_view title, std::string_view key) {
  const std::size_t at = title.find(key);
  if (at == std::string_view::npos) return {};
  std::string_view rest = trim(title.substr(at + key.size()));
  if (rest.empty() || rest.front() != '=') return {};
  rest = trim(rest.substr(1));
  return std::string(rest.substr(0, rest.find_first_of(" ,\t")));
}

struct Header {
  std::uint64_t atoms = 0;
  std::uint64_t atom_types = 0;
  bool has_atoms = false;
  double lo[3] = {-0.5, -0.5, -0.5}, hi[3] = {0.5, 0.5, 0.5};  // read_data's default box
  double xy = 0, xz = 0, yz = 0;
  bool box_given = false, triclinic = false;
};

// Per atom type: what Masses and Atom Type Labels said about it.
struct TypeInfo {
  std::optional<double> mass;
  std::string label;
};

class DataFileReader {
 public:
  DataFileReader(const std::string& path, const LoadOptions& options)
      : path_(path), options_(options), reader_(std::make_unique<LineReader>(path)) {}

  Scene load() {
    if (options_.timestep)
      throw InputError(path_ + ": --timestep applies to LAMMPS dumps; a LAMMPS data file holds one configuration");
    if (!options_.atom_style.empty() && !find_atom_style(options_.atom_style))
      throw InputError("--atom-style '" + options_.atom_style + "' is not one of " + supported_atom_style_names());
    std::string_view line;
    if (!reader_->next(line)) throw InputError(path_ + ": empty file");
    units_ = title_value(line, "units");
    title_timestep_ = title_value(line, "timestep");

    std::optional<std::string> section = read_header();
    while (section) {
      const std::string name = *section;
      const std::uint64_t name_line = reader_->line_number();
      const std::string style_comment(comment_of(current_line_));
      if (name == "Atoms") {
        if (atoms_seen_) throw InputError(where("Atoms"), "a second Atoms section");
        if (!header_.has_atoms) throw InputError(where("Atoms"), "the header declares no 'N atoms'");
        atoms_seen_ = true;
        if (needs_masses(style_comment) && !masses_seen_) {
          deferred_atoms_ = Deferred{reader_->offset_after_line(), name_line, style_comment};
          skip_records(header_.atoms, "Atoms");
        } else {
          read_atoms(style_comment, name_line);
        }
      } else if (name == "Masses") {
        if (masses_seen_) throw InputError(where("Masses"), "a second Masses section");
        masses_seen_ = true;
        read_masses();
      } else if (name == "Atom Type Labels") {
        read_type_labels();
      } else {
        skipped_ += (skipped_.empty() ? "" : ", ") + name;
        section = skip_section();
        continue;
      }
      section = next_section_after(name);
    }
    if (!atoms_seen_) throw InputError(path_ + ": no Atoms section (is this a LAMMPS data file?)");
    if (deferred_atoms_) {
      reader_ = std::make_unique<LineReader>(path_, deferred_atoms_->offset);
      reader_->continue_line_numbers_after(deferred_atoms_->name_line);
      read_atoms(deferred_atoms_->style_comment, deferred_atoms_->name_line);
    }
    if (!skipped_.empty()) builder_->add_note("sections skipped: " + skipped_);
    return std::move(*builder_).finish();
  }

 private:
  struct Deferred {
    std::uint64_t offset, name_line;
    std::string style_comment;
  };

  InputLocation where(std::string field = {}) const {
    return InputLocation::at_line(path_, reader_->line_number(), std::move(field));
  }

  bool next_line(std::string_view& content) {
    if (!reader_->next(current_line_)) return false;
    content = content_of(current_line_);
    return true;
  }

  // Whether Atoms needs the Masses (for radii): not with --radius, nor for a style with diameters.
  bool needs_masses(const std::string& style_comment) const {
    if (options_.radius) return false;
    std::string style = options_.atom_style;
    if (style.empty()) style = std::string(style_comment.substr(0, style_comment.find_first_of(" \t")));
    const AtomStyle* known = find_atom_style(style);
    return !known || known->column("diameter") < 0;
  }

  // Header lines up to the first section name, which it returns (nullopt at end of file).
  std::optional<std::string> read_header() {
    std::string_view content;
    std::vector<std::string_view> tok;
    while (next_line(content)) {
      if (content.empty()) continue;
      if (starts_like_a_name(content)) {
        if (auto name = section_name(content)) return name;
        throw InputError(where(), "unknown section " + quoted_field(content) + " (expected a header line or a section such as Atoms)");
      }
      split_fields(content, ' ', tok);
      const auto ends_with = [&](std::initializer_list<std::string_view> words) {
        if (tok.size() < words.size()) return false;
        std::size_t i = tok.size() - words.size();
        for (std::string_view w : words)
          if (tok[i++] != w) return false;
        return true;
      };
      if (ends_with({"atom", "types"})) header_.atom_types = header_count(tok[0], "atom types");
      else if (ends_with({"atoms"}) && tok.size() == 2) {
        header_.atoms = header_count(tok[0], "atoms");
        header_.has_atoms = true;
      } else if (ends_with({"xlo", "xhi"})) read_bounds(tok, 0, "xlo xhi");
      else if (ends_with({"ylo", "yhi"})) read_bounds(tok, 1, "ylo yhi");
      else if (ends_with({"zlo", "zhi"})) read_bounds(tok, 2, "zlo zhi");
      else if (ends_with({"xy", "xz", "yz"})) {
        if (tok.size() != 6 || !parse_number(tok[0], header_.xy) || !parse_number(tok[1], header_.xz) ||
            !parse_number(tok[2], header_.yz) || !std::isfinite(header_.xy) || !std::isfinite(header_.xz) ||
            !std::isfinite(header_.yz))
          throw InputError(where("xy xz yz"), "expected three finite tilt factors, found " + quoted_field(content));
        header_.triclinic = true;
      } else if (ends_with({"avec"}) || ends_with({"bvec"}) || ends_with({"cvec"}) || ends_with({"abc", "origin"})) {
        throw InputError(where(tok.back() == "origin" ? "abc origin" : std::string(tok.back())),
                         "general triclinic boxes are not supported; write the file with a restricted triclinic "
                         "box (xlo xhi, ylo yhi, zlo zhi, xy xz yz)");
      } else {
        std::int64_t ignored = 0;  // the other counts (bonds, angles, bond types, extra ...): not needed
        if (!parse_integer(tok[0], ignored))
          throw InputError(where(), "expected a header line such as '100 atoms', found " + quoted_field(content));
      }
    }
    return std::nullopt;
  }

  std::uint64_t header_count(std::string_view field, const char* what) {
    std::int64_t n = 0;
    if (!parse_integer(field, n) || n < 0)
      throw InputError(where(what), "expected a count, found " + quoted_field(field));
    return static_cast<std::uint64_t>(n);
  }

  void read_bounds(const std::vector<std::string_view>& tok, int axis, const char* field) {
    double lo = 0, hi = 0;
    if (tok.size() != 4 || !parse_number(tok[0], lo) || !parse_number(tok[1], hi) || !std::isfinite(lo) || !std::isfinite(hi))
      throw InputError(where(field), "expected two finite bounds, found " + quoted_field(content_of(current_line_)));
    if (!(hi > lo)) throw InputError(where(field), "the upper bound must be above the lower one");
    header_.lo[axis] = lo;
    header_.hi[axis] = hi;
    header_.box_given = true;
  }

  // After a section read record by record: the next section name, or nullopt at end of file.
  std::optional<std::string> next_section_after(const std::string& previous) {
    std::string_view content;
    while (next_line(content)) {
      if (content.empty()) continue;
      if (auto name = section_name(content)) return name;
      if (starts_like_a_name(content)) {
        skipped_ += (skipped_.empty() ? "" : ", ") + std::string(content);
        return skip_section();
      }
      throw InputError(where(), "more records in " + previous + " than the header declares; found " + quoted_field(content));
    }
    return std::nullopt;
  }

  // Skips lines up to the next known section name (returned) or the end of the file.
  std::optional<std::string> skip_section() {
    std::string_view content;
    while (next_line(content))
      if (auto name = section_name(content)) return name;
    return std::nullopt;
  }

  // The first record of a section: blank lines after the name line are skipped.
  void first_record(std::string_view& content, const char* section, std::uint64_t declared) {
    while (next_line(content))
      if (!content.empty()) return;
    throw InputError(where(section), std::string("file ends before the records of ") + section + " (" +
                                         std::to_string(declared) + " declared)");
  }

  void next_record(std::string_view& content, const char* section, std::uint64_t index, std::uint64_t declared) {
    if (!next_line(content))
      throw InputError(where(section), std::string("file ends inside ") + section + " after " + std::to_string(index) +
                                           " of " + std::to_string(declared) + " records");
    if (content.empty())
      throw InputError(where(section), std::string("blank line inside ") + section + " after " + std::to_string(index) +
                                           " of " + std::to_string(declared) + " records");
  }

  void skip_records(std::uint64_t count, const char* section) {
    if (count == 0) return;
    std::string_view content;
    first_record(content, section, count);
    for (std::uint64_t i = 1; i < count; ++i) next_record(content, section, i, count);
  }

  // A type written as a number (1..atom types) or as a label of Atom Type Labels.
  std::uint64_t parse_type(std::string_view field) {
    std::int64_t t = 0;
    if (parse_integer(field, t)) {
      if (t < 1 || (header_.atom_types > 0 && static_cast<std::uint64_t>(t) > header_.atom_types))
        throw InputError(where("type"), "type " + std::to_string(t) + " is outside 1.." +
                                            std::to_string(header_.atom_types) + " (the header's atom types)");
      return static_cast<std::uint64_t>(t);
    }
    for (std::size_t i = 1; i < types_.size(); ++i)
      if (!types_[i].label.empty() && types_[i].label == field) return i;
    throw InputError(where("type"), "not a type number or a label of Atom Type Labels: " + quoted_field(field));
  }

  void require_atom_types(const char* section) {
    if (header_.atom_types == 0)
      throw InputError(where(section), std::string(section) + " needs the header's 'N atom types'");
    if (header_.atom_types > reader_->file_size())
      throw InputError(where(section), "the header's " + std::to_string(header_.atom_types) +
                                           " atom types exceed what the file could hold");
    types_.resize(header_.atom_types + 1);
  }

  void read_masses() {
    require_atom_types("Masses");
    std::string_view content;
    std::vector<std::string_view> tok;
    for (std::uint64_t i = 0; i < header_.atom_types; ++i) {
      if (i == 0) first_record(content, "Masses", header_.atom_types);
      else next_record(content, "Masses", i, header_.atom_types);
      split_fields(content, ' ', tok);
      if (tok.size() != 2) throw InputError(where("Masses"), "expected 'type mass', found " + quoted_field(content));
      const std::uint64_t type = parse_type(tok[0]);
      double mass = 0;
      if (!parse_number(tok[1], mass) || !(mass > 0) || !std::isfinite(mass))
        throw InputError(where("mass"), "expected a positive mass, found " + quoted_field(tok[1]));
      types_[type].mass = mass;
    }
  }

  void read_type_labels() {
    require_atom_types("Atom Type Labels");
    std::string_view content;
    std::vector<std::string_view> tok;
    for (std::uint64_t i = 0; i < header_.atom_types; ++i) {
      if (i == 0) first_record(content, "Atom Type Labels", header_.atom_types);
      else next_record(content, "Atom Type Labels", i, header_.atom_types);
      split_fields(content, ' ', tok);
      std::int64_t t = 0;
      if (tok.size() != 2 || !parse_integer(tok[0], t) || t < 1 || static_cast<std::uint64_t>(t) > header_.atom_types)
        throw InputError(where("Atom Type Labels"), "expected 'type label' with a type in 1.." +
                                                        std::to_string(header_.atom_types) + ", found " + quoted_field(content));
      types_[static_cast<std::size_t>(t)].label = std::string(tok[1]);
    }
  }

  // The style --atom-style or the "Atoms # style" comment names (the option wins, as in LAMMPS,
  // where the comment is only a check); nullptr when neither does.
  const AtomStyle* named_style(const std::string& style_comment, std::uint64_t name_line) {
    std::vector<std::string_view> words;
    split_fields(style_comment, ' ', words);
    const std::string file_style = words.empty() ? "" : std::string(words[0]);
    if (!options_.atom_style.empty()) {
      if (!file_style.empty() && file_style != options_.atom_style)
        notes_.push_back("Atoms read as --atom-style " + options_.atom_style + ", not the file's '" + file_style + "'");
      return find_atom_style(options_.atom_style);
    }
    if (file_style.empty()) return nullptr;
    const AtomStyle* style = find_atom_style(file_style);
    if (!style)
      throw InputError(InputLocation::at_line(path_, name_line, "atom style"),
                       "atom style " + quoted_field(style_comment) + " (from 'Atoms # " + file_style +
                           "') is not supported; supported: " + supported_atom_style_names());
    return style;
  }

  const AtomStyle& inferred_style(std::size_t columns) {
    const std::vector<const AtomStyle*> candidates = atom_styles_with_column_count(columns);
    if (candidates.size() == 1) {
      notes_.push_back("atom style " + std::string(candidates[0]->name) + ", inferred from " + std::to_string(columns) +
                       " columns (the file does not name it)");
      return *candidates[0];
    }
    std::string names;
    for (const AtomStyle* s : candidates) names += (names.empty() ? "" : ", ") + std::string(s->name);
    throw InputError(where("Atoms"), std::to_string(columns) + " columns and no 'Atoms # style' comment: " +
                                         (candidates.empty() ? "no supported style has that many (" + supported_atom_style_names() + ")"
                                                             : "the style could be " + names) +
                                         "; name it with --atom-style");
  }

  // Per type, the van der Waals radius of the element its mass suggests; empty when any type has
  // none (then the builder estimates one radius for all), with a note saying why.
  std::vector<double> radii_from_masses() {
    if (options_.radius) return {};
    if (!options_.radius_table.empty()) {
      if (auto radii = radii_from_table()) return *radii;
    }
    if (units_ == "lj" || (!units_.empty() && units_ != "real" && units_ != "metal")) {
      notes_.push_back("units " + units_ + ": elements are not guessed from masses");
      return {};
    }
    if (!masses_seen_) {
      notes_.push_back("no Masses section: no elements to take radii from");
      return {};
    }
    std::vector<double> radii(types_.size(), 0.0);
    std::string missing, guessed;
    for (std::size_t t = 1; t < types_.size(); ++t) {
      const std::optional<ElementByMass> element = types_[t].mass ? element_from_mass(*types_[t].mass) : std::nullopt;
      const std::optional<double> r = element ? van_der_waals_radius(element->symbol) : std::nullopt;
      char mass[32];
      std::snprintf(mass, sizeof mass, "%.6g", types_[t].mass.value_or(0.0));
      if (!r) {
        missing += (missing.empty() ? "" : ", ") + std::to_string(t) + " (mass " + mass +
                   (element ? ", " + std::string(element->symbol) + ", without a van der Waals radius)" : ", no element)");
        continue;
      }
      radii[t] = *r;
      guessed += (guessed.empty() ? "" : ", ") + std::to_string(t) + " " + std::string(element->symbol);
    }
    if (!missing.empty()) {
      notes_.push_back("no radius from masses for type(s) " + missing);
      return {};
    }
    notes_.push_back("radii from the van der Waals radius of the element each type's mass suggests (" + guessed +
                     "), in Angstrom" + (units_.empty() ? " (the title names no units; assumed real or metal)" : ""));
    return radii;
  }

  // Per type, the --radius-table entry for its number or its label (Atom Type Labels); nullopt
  // (with a note) when a type has none, and the masses are tried instead.
  std::optional<std::vector<double>> radii_from_table() {
    const RadiusTable table = RadiusTable::load(options_.radius_table);
    if (types_.size() < 2) types_.resize(header_.atom_types + 1);
    std::vector<double> radii(types_.size(), 0.0);
    for (std::size_t t = 1; t < types_.size(); ++t) {
      std::optional<double> r = table.find(std::to_string(t));
      if (!r && !types_[t].label.empty()) r = table.find(types_[t].label);
      if (!r) {
        notes_.push_back(options_.radius_table + " has no radius for type " + std::to_string(t) + ": radii from masses instead");
        return std::nullopt;
      }
      radii[t] = *r;
    }
    if (types_.size() < 2) return std::nullopt;
    notes_.push_back("radii by type from " + options_.radius_table);
    return radii;
  }

  void read_atoms(const std::string& style_comment, std::uint64_t name_line) {
    if (header_.atoms == 0) throw InputError(path_ + ": no particles (the header says 0 atoms)");
    const AtomStyle* named = named_style(style_comment, name_line);
    std::string_view content;
    std::vector<std::string_view> tok;
    first_record(content, "Atoms", header_.atoms);
    split_fields(content, ' ', tok);
    const AtomStyle& style = named ? *named : inferred_style(tok.size());
    const std::size_t n = style.columns.size();
    const bool images_in_first = tok.size() == n + 3;
    const int diameter = style.column("diameter"), id_column = style.column("id"), type_column = style.column("type");
    const int pos[3] = {style.column("x"), style.column("y"), style.column("z")};
    const std::vector<double> type_radii = diameter >= 0 ? std::vector<double>{} : radii_from_masses();

    ColumnLayout layout;
    layout.has_radius = diameter >= 0 || !type_radii.empty();
    layout.radius_field = diameter >= 0 ? "diameter" : "type";
    std::vector<int> attribute_columns;
    for (std::size_t c = 0; c < n; ++c) {
      if (static_cast<int>(c) == diameter || static_cast<int>(c) == pos[0] || static_cast<int>(c) == pos[1] ||
          static_cast<int>(c) == pos[2])
        continue;
      attribute_columns.push_back(static_cast<int>(c));
      layout.attribute_names.emplace_back(style.columns[c]);
    }
    if (images_in_first) layout.attribute_names.insert(layout.attribute_names.end(), {"ix", "iy", "iz"});

    const Header& h = header_;
    const Vec3d a{h.hi[0] - h.lo[0], 0, 0}, b{h.xy, h.hi[1] - h.lo[1], 0}, c{h.xz, h.yz, h.hi[2] - h.lo[2]};
    builder_.emplace(path_, "lammps data (atom style " + std::string(style.name) + ")", options_, std::move(layout));
    SceneBuilder& builder = *builder_;
    builder.set_box({{h.lo[0], h.lo[1], h.lo[2]}, a, b, c});
    builder.declare_count(header_.atoms, reader_->file_size() / 10, RecordRef::line(name_line));  // "1 1 0 0 0\n"
    for (std::string& note : notes_) builder.add_note(std::move(note));
    if (!title_timestep_.empty()) builder.add_note("timestep " + title_timestep_ + " (from the title line)");
    if (!h.box_given) builder.add_note("no box in the header: read_data's default, -0.5..0.5 on each axis");

    std::vector<double> values(n);
    std::vector<float> attributes(attribute_columns.size() + (images_in_first ? 3 : 0));
    bool any_image = false;
    for (std::uint64_t i = 0; i < header_.atoms; ++i) {
      if (i > 0) {
        next_record(content, "Atoms", i, header_.atoms);
        split_fields(content, ' ', tok);
      }
      if (tok.size() != n && tok.size() != n + 3)
        throw InputError(where(), "expected " + std::to_string(n) + " columns (atom style " + std::string(style.name) +
                                      ", plus optionally 3 image flags), found " + std::to_string(tok.size()));
      std::int64_t id = 0;
      if (!parse_integer(tok[static_cast<std::size_t>(id_column)], id) || id < 1 || id > 0xFFFFFFFFll)
        throw InputError(where("id"), "expected an atom id in 1..4294967295, found " + quoted_field(tok[static_cast<std::size_t>(id_column)]));
      const std::uint64_t type = parse_type(tok[static_cast<std::size_t>(type_column)]);
      for (std::size_t k = 0; k < n; ++k) {
        if (static_cast<int>(k) == id_column) values[k] = static_cast<double>(id);
        else if (static_cast<int>(k) == type_column) values[k] = static_cast<double>(type);
        else if (!parse_number(tok[k], values[k]))
          throw InputError(where(std::string(style.columns[k])), "not a number: " + quoted_field(tok[k]));
      }
      std::int64_t image[3] = {0, 0, 0};
      if (tok.size() == n + 3) {
        for (int axis = 0; axis < 3; ++axis) {
          const std::string_view f = tok[n + static_cast<std::size_t>(axis)];
          if (!parse_integer(f, image[axis]) || image[axis] < -(1 << 20) || image[axis] > (1 << 20))
            throw InputError(where(std::string("i") + "xyz"[axis]), "expected an image flag (an integer), found " + quoted_field(f));
        }
        any_image = any_image || image[0] || image[1] || image[2];
      }
      double p[3] = {values[static_cast<std::size_t>(pos[0])], values[static_cast<std::size_t>(pos[1])],
                     values[static_cast<std::size_t>(pos[2])]};
      if (options_.unwrap) {
        const double ix = static_cast<double>(image[0]), iy = static_cast<double>(image[1]), iz = static_cast<double>(image[2]);
        p[0] += ix * a.x + iy * b.x + iz * c.x;
        p[1] += iy * b.y + iz * c.y;
        p[2] += iz * c.z;
      }
      const double r = diameter >= 0 ? 0.5 * values[static_cast<std::size_t>(diameter)]
                       : type_radii.empty() ? 0.0
                                            : type_radii[type < type_radii.size() ? type : 0];
      for (std::size_t k = 0; k < attribute_columns.size(); ++k)
        attributes[k] = static_cast<float>(values[static_cast<std::size_t>(attribute_columns[k])]);
      if (images_in_first)
        for (int axis = 0; axis < 3; ++axis)
          attributes[attribute_columns.size() + static_cast<std::size_t>(axis)] = static_cast<float>(image[axis]);
      builder.add(p, r, attributes.data(), RecordRef::line(reader_->line_number()), static_cast<std::uint32_t>(id));
    }
    if (options_.unwrap)
      builder.add_note(any_image ? "positions unwrapped by the image flags (--unwrap)"
                                 : "--unwrap: every image flag is 0 or absent, positions unchanged");
  }

  const std::string& path_;
  const LoadOptions& options_;
  std::unique_ptr<LineReader> reader_;
  std::string_view current_line_;
  std::string units_, title_timestep_;
  Header header_;
  std::vector<TypeInfo> types_;  // by type number; [0] unused
  bool atoms_seen_ = false, masses_seen_ = false;
  std::optional<Deferred> deferred_atoms_;
  std::optional<SceneBuilder> builder_;
  std::vector<std::string> notes_;
  std::string skipped_;
};

}  // namespace

Scene load_lammps_data(const std::string& path, const LoadOptions& options) { return DataFileReader(path, options).load(); }

}  // namespace vicinity
