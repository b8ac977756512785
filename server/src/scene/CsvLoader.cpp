// CSV with a header row: x, y, z required (also ParaView's "Points:0..2"); radius or diameter
// optional; every other numeric column becomes an attribute. The delimiter (',', ';', tab or
// spaces) is taken from the header. A column whose first value is not a number (e.g. a label) is
// skipped with a note; an empty attribute field is NaN; an empty or non-numeric position is an error.
#include <cmath>
#include <limits>

#include "base/InputError.h"
#include "scene/ColumnNames.h"
#include "scene/Fields.h"
#include "scene/FileReader.h"
#include "scene/FormatLoaders.h"
#include "scene/SceneBuilder.h"

namespace vicinity {

namespace {

char detect_delimiter(std::string_view header) {
  for (char c : {',', ';', '\t'})
    if (header.find(c) != std::string_view::npos) return c;
  return ' ';
}

std::string unquote(std::string_view s) {
  s = trim(s);
  if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front()) s = s.substr(1, s.size() - 2);
  return std::string(s);
}

bool is_blank(std::string_view line) { return trim(line).empty(); }

}  // namespace

Scene load_csv(const std::string& path, const LoadOptions& options) {
  LineReader reader(path);
  std::string_view line;
  do {
    if (!reader.next(line)) throw InputError(path + ": empty file: a CSV needs a header row naming x, y, z");
  } while (is_blank(line) || trim(line).front() == '#');

  const char delimiter = detect_delimiter(line);
  std::vector<std::string_view> fields;
  split_fields(line, delimiter, fields);
  std::vector<std::string> names;
  for (std::string_view f : fields) names.push_back(unquote(f));
  const std::uint64_t header_line = reader.line_number();
  if (auto dup = duplicate_name(names))
    throw InputError(InputLocation::at_line(path, header_line, *dup), "column name appears twice in the header");

  const int pos[3] = {find_column(names, {"x", "Points:0", "Points_0"}), find_column(names, {"y", "Points:1", "Points_1"}),
                      find_column(names, {"z", "Points:2", "Points_2"})};
  for (int axis = 0; axis < 3; ++axis) {
    if (pos[axis] < 0) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      throw InputError(InputLocation::at_line(path, header_line, std::string(1, "xyz"[axis])),
                       "missing column in the header (a CSV needs x, y, z; found: " + list + ")");
    }
  }
  const RadiusColumn radius = find_radius_column(names);

  // The first data row decides which of the other columns are numeric attributes.
  std::vector<std::string> notes;
  bool have_row = false;
  while ((have_row = reader.next(line)) && is_blank(line)) {}
  if (!have_row) throw InputError(path + ": no particles (the file has a header but no data rows)");
  split_fields(line, delimiter, fields);
  std::vector<int> attribute_columns;
  ColumnLayout layout;
  for (int axis = 0; axis < 3; ++axis) layout.position_fields[axis] = names[static_cast<std::size_t>(pos[axis])];
  layout.has_radius = radius.index >= 0;
  if (layout.has_radius) layout.radius_field = names[static_cast<std::size_t>(radius.index)];
  for (int c = 0; c < static_cast<int>(names.size()); ++c) {
    if (c == pos[0] || c == pos[1] || c == pos[2] || c == radius.index) continue;
    double ignored;
    const std::string_view first = c < static_cast<int>(fields.size()) ? trim(fields[static_cast<std::size_t>(c)]) : "";
    if (!first.empty() && !parse_number(first, ignored)) {
      notes.push_back("column '" + names[static_cast<std::size_t>(c)] + "' is not numeric and was skipped");
      continue;
    }
    attribute_columns.push_back(c);
    layout.attribute_names.push_back(names[static_cast<std::size_t>(c)]);
  }

  SceneBuilder builder(path, "csv", options, std::move(layout));
  for (auto& note : notes) builder.add_note(std::move(note));
  std::vector<float> attributes(attribute_columns.size());
  const auto field_error = [&](int column, const std::string& why) {
    return InputError(InputLocation::at_line(path, reader.line_number(), names[static_cast<std::size_t>(column)]), why);
  };
  do {
    if (is_blank(line)) continue;
    split_fields(line, delimiter, fields);
    if (fields.size() != names.size())
      throw InputError(InputLocation::at_line(path, reader.line_number()),
                       "expected " + std::to_string(names.size()) + " fields as in the header, found " +
                           std::to_string(fields.size()));
    double position[3];
    for (int axis = 0; axis < 3; ++axis)
      if (!parse_number(fields[static_cast<std::size_t>(pos[axis])], position[axis]))
        throw field_error(pos[axis], "not a number: " + quoted_field(fields[static_cast<std::size_t>(pos[axis])]));
    double r = 0.0;
    if (radius.index >= 0) {
      if (!parse_number(fields[static_cast<std::size_t>(radius.index)], r))
        throw field_error(radius.index, "not a number: " + quoted_field(fields[static_cast<std::size_t>(radius.index)]));
      if (radius.is_diameter) r *= 0.5;
    }
    for (std::size_t a = 0; a < attribute_columns.size(); ++a) {
      const std::string_view f = fields[static_cast<std::size_t>(attribute_columns[a])];
      double v = std::numeric_limits<double>::quiet_NaN();
      if (!trim(f).empty() && !parse_number(f, v)) throw field_error(attribute_columns[a], "not a number: " + quoted_field(f));
      attributes[a] = static_cast<float>(v);
    }
    builder.add(position, r, attributes.data(), RecordRef::line(reader.line_number()));
  } while (reader.next(line));
  return std::move(builder).finish();
}

}  // namespace vicinity
