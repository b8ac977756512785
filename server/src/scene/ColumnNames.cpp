#include "scene/ColumnNames.h"

#include <set>

#include "scene/Fields.h"

namespace vicinity {

int find_column(const std::vector<std::string>& names, std::initializer_list<std::string_view> aliases) {
  for (std::string_view alias : aliases)
    for (std::size_t i = 0; i < names.size(); ++i)
      if (iequals(names[i], alias)) return static_cast<int>(i);
  return -1;
}

RadiusColumn find_radius_column(const std::vector<std::string>& names) {
  if (int i = find_column(names, {"radius", "r", "rad"}); i >= 0) return {i, false};
  if (int i = find_column(names, {"diameter", "diam"}); i >= 0) return {i, true};
  return {};
}

std::optional<std::string> duplicate_name(const std::vector<std::string>& names) {
  std::set<std::string> seen;
  for (const std::string& n : names)
    if (!seen.insert(n).second) return n;
  return std::nullopt;
}

}  // namespace vicinity
