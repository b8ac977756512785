#include "scene/RadiusTable.h"

#include <cmath>

#include "base/InputError.h"
#include "scene/Fields.h"
#include "scene/FileReader.h"

namespace vicinity {

RadiusTable RadiusTable::load(const std::string& path) {
  RadiusTable table;
  table.path_ = path;
  LineReader reader(path);
  std::string_view line;
  std::vector<std::string_view> tok;
  while (reader.next(line)) {
    const std::string_view content = trim(line.substr(0, line.find('#')));
    if (content.empty()) continue;
    split_fields(content, ' ', tok);
    const auto where = [&](const char* field) { return InputLocation::at_line(path, reader.line_number(), field); };
    if (tok.size() != 2) throw InputError(where("radius"), "expected 'KEY RADIUS' (an element or type and a radius), found " + quoted_field(content));
    double r = 0;
    if (!parse_number(tok[1], r) || !(r > 0) || !std::isfinite(r))
      throw InputError(where("radius"), "expected a positive radius, found " + quoted_field(tok[1]));
    for (const auto& [key, ignored] : table.entries_)
      if (key == tok[0]) throw InputError(where("key"), quoted_field(tok[0]) + " is given twice");
    table.entries_.emplace_back(std::string(tok[0]), r);
  }
  if (table.entries_.empty()) throw InputError(path + ": no 'KEY RADIUS' lines");
  return table;
}

std::optional<double> RadiusTable::find(std::string_view key) const {
  key = trim(key);
  for (const auto& [k, r] : entries_)
    if (k == key) return r;
  for (const auto& [k, r] : entries_)
    if (iequals(k, key)) return r;
  return std::nullopt;
}

}  // namespace vicinity
