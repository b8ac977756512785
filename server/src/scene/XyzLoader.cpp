// XYZ: a count line, a comment line, then "element x y z [more columns]" per atom; the first
// frame of a multi-frame file, or (options.step_start, a step of a series: scene/Series.h) the
// frame that begins there. Radii come from the element's van der Waals radius unless the file
// or --radius gives one. Extended XYZ (a comment with Properties=name:type:count:...) names the
// columns: species, pos, radius, and the numeric ones become attributes (logical ones, T / F, as
// 1 / 0); plain XYZ's extra columns become attributes "column5", "column6", ... (1-based column
// numbers).
#include <optional>

#include "base/InputError.h"
#include "scene/ColumnNames.h"
#include "scene/ElementRadii.h"
#include "scene/RadiusTable.h"
#include "scene/Fields.h"
#include "scene/FileReader.h"
#include "scene/FormatLoaders.h"
#include "scene/SceneBuilder.h"

namespace vicinity {

namespace {

// Where each value of a line goes. Columns are 0-based token indices.
struct XyzColumns {
  int species = 0;
  int position = 1;  // first of three
  int radius = -1;
  std::size_t count = 4;                     // tokens per line
  std::vector<std::pair<int, std::string>> attributes;
  std::vector<bool> logical;                 // per attribute: an extended XYZ L column (T / F)
};

// A value of an extended XYZ logical column: T / F as ASE writes them, True / False, or a number.
bool parse_logical(std::string_view field, double& out) {
  field = trim(field);
  if (iequals(field, "T") || iequals(field, "true")) { out = 1.0; return true; }
  if (iequals(field, "F") || iequals(field, "false")) { out = 0.0; return true; }
  return parse_number(field, out);
}

XyzColumns plain_columns(std::size_t tokens) {
  XyzColumns c;
  c.count = tokens;
  for (std::size_t t = 4; t < tokens; ++t) c.attributes.emplace_back(static_cast<int>(t), "column" + std::to_string(t + 1));
  c.logical.assign(c.attributes.size(), false);
  return c;
}

// Parses "Properties=species:S:1:pos:R:3:..." from an extended XYZ comment line.
std::optional<XyzColumns> extended_columns(std::string_view comment, const InputLocation& where) {
  const std::size_t at = comment.find("Properties=");
  if (at == std::string_view::npos) return std::nullopt;
  std::string_view spec = comment.substr(at + 11);
  if (!spec.empty() && spec.front() == '"') {  // extended XYZ lets any value be quoted
    spec.remove_prefix(1);
    spec = spec.substr(0, spec.find('"'));
  } else {
    spec = spec.substr(0, spec.find_first_of(" \t"));
  }
  std::vector<std::string_view> parts;
  split_fields(spec, ':', parts);
  if (parts.size() % 3 != 0) throw InputError(where, "Properties= must be name:type:count triples, found " + quoted_field(spec));
  XyzColumns c;
  c.species = c.position = -1;
  int column = 0;
  for (std::size_t i = 0; i < parts.size(); i += 3) {
    const std::string name(parts[i]);
    const std::string_view type = parts[i + 1];
    std::int64_t n = 0;
    if (!parse_integer(parts[i + 2], n) || n < 1 || n > 64) throw InputError(where, "bad column count for " + quoted_field(name));
    if (iequals(name, "species") && type == "S") c.species = column;
    else if (iequals(name, "pos") && type == "R" && n == 3) c.position = column;
    else if ((iequals(name, "radius") || iequals(name, "radii")) && type == "R" && n == 1) c.radius = column;
    else if (type == "R" || type == "I" || type == "L")
      for (int k = 0; k < n; ++k) {
        c.attributes.emplace_back(column + k, n == 1 ? name : name + "_" + std::to_string(k));
        c.logical.push_back(type == "L");
      }
    column += static_cast<int>(n);
  }
  if (c.position < 0) throw InputError(where, "Properties= has no pos:R:3 column");
  c.count = static_cast<std::size_t>(column);
  return c;
}

}  // namespace

Scene load_xyz(const std::string& path, const LoadOptions& options) {
  if (options.timestep) throw InputError(path + ": --timestep applies to LAMMPS dumps; an XYZ file loads its first frame");
  const RadiusTable table = options.radius_table.empty() ? RadiusTable() : RadiusTable::load(options.radius_table);
  LineReader reader(path, options.step_start ? options.step_start->offset : 0);
  if (options.step_start) reader.continue_line_numbers_after(options.step_start->line_before);
  std::string_view line;
  std::int64_t count = 0;
  if (!reader.next(line)) throw InputError(path + (options.step_start ? ": file ends before the step" : ": empty file"));
  const std::uint64_t count_line = reader.line_number();
  if (!parse_integer(line, count) || count < 0)
    throw InputError(InputLocation::at_line(path, count_line, "count"),
                     std::string(options.step_start ? "the first line of a frame" : "the first line of an XYZ file") +
                         " must be the atom count, found " + quoted_field(line));
  if (!reader.next(line)) throw InputError(InputLocation::at_line(path, count_line + 1), "file ends before the comment line");
  const std::optional<XyzColumns> extended = extended_columns(line, InputLocation::at_line(path, count_line + 1, "Properties"));

  std::vector<std::string_view> tok;
  std::optional<XyzColumns> columns = extended;
  std::optional<SceneBuilder> builder;
  std::vector<float> attributes;
  for (std::int64_t i = 0; i < count; ++i) {
    if (!reader.next(line))
      throw InputError(InputLocation::at_line(path, reader.line_number() + 1),
                       "file ends after " + std::to_string(i) + " of the " + std::to_string(count) + " atoms in line " +
                           std::to_string(count_line));
    const auto where = [&](std::string field = {}) { return InputLocation::at_line(path, reader.line_number(), std::move(field)); };
    split_fields(line, ' ', tok);
    if (!columns) {
      if (tok.size() < 4) throw InputError(where(), "expected 'element x y z', found " + quoted_field(line));
      columns = plain_columns(tok.size());
    }
    if (!builder) {
      ColumnLayout layout;
      layout.has_radius = columns->radius >= 0 || columns->species >= 0;
      layout.radius_field = columns->radius >= 0 ? "radius" : "element";
      for (const auto& [c, name] : columns->attributes) layout.attribute_names.push_back(name);
      attributes.resize(columns->attributes.size());
      builder.emplace(path, extended ? "extended xyz" : "xyz", options, std::move(layout));
      builder->declare_count(static_cast<std::uint64_t>(count), reader.file_size() / 8, RecordRef::line(count_line));  // "C 1 2 3\n"
      if (options.step_start) builder->add_note("step " + std::to_string(options.step_start->index) + " of the series");
      if (columns->radius < 0 && columns->species >= 0 && !options.radius)
        builder->add_note(table.empty() ? "radii from the van der Waals radius of each element (Bondi 1964, Mantina 2009), in Angstrom"
                                        : "radii from " + table.path() + ", else the van der Waals radius of each element, in Angstrom");
    }
    if (tok.size() != columns->count)
      throw InputError(where(), "expected " + std::to_string(columns->count) + " columns, found " + std::to_string(tok.size()));
    double p[3];
    for (int axis = 0; axis < 3; ++axis) {
      const std::string_view f = tok[static_cast<std::size_t>(columns->position + axis)];
      if (!parse_number(f, p[axis])) throw InputError(where(std::string(1, "xyz"[axis])), "not a number: " + quoted_field(f));
    }
    double r = 0.0;
    if (columns->radius >= 0) {
      const std::string_view f = tok[static_cast<std::size_t>(columns->radius)];
      if (!parse_number(f, r)) throw InputError(where("radius"), "not a number: " + quoted_field(f));
    } else if (columns->species >= 0 && !options.radius) {
      const std::string_view element = tok[static_cast<std::size_t>(columns->species)];
      std::optional<double> vdw = table.find(element);
      if (!vdw) vdw = van_der_waals_radius(element);
      if (!vdw) throw InputError(where("element"), "no van der Waals radius known for " + quoted_field(element) + "; give one with --radius or --radius-table");
      r = *vdw;
    }
    for (std::size_t a = 0; a < columns->attributes.size(); ++a) {
      const std::string_view f = tok[static_cast<std::size_t>(columns->attributes[a].first)];
      double v = 0;
      const bool ok = columns->logical[a] ? parse_logical(f, v) : parse_number(f, v);
      if (!ok) throw InputError(where(columns->attributes[a].second), "not a number: " + quoted_field(f));
      attributes[a] = static_cast<float>(v);
    }
    builder->add(p, r, attributes.data(), RecordRef::line(reader.line_number()));
  }
  if (!builder) throw InputError(path + ": no particles (the count line says 0)");
  return std::move(*builder).finish();
}

}  // namespace vicinity
