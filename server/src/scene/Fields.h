// Splitting text records into fields and parsing numbers, shared by the text loaders.
// Allocation-free after warm-up: the output vector is reused line to line.
#pragma once

#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace vicinity {

// Splits on `delimiter`; ' ' means any run of spaces and tabs (and ignores leading/trailing ones).
inline void split_fields(std::string_view line, char delimiter, std::vector<std::string_view>& out) {
  out.clear();
  if (delimiter == ' ') {
    std::size_t i = 0;
    const std::size_t n = line.size();
    for (;;) {
      while (i < n && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i == n) return;
      const std::size_t start = i;
      while (i < n && line[i] != ' ' && line[i] != '\t') ++i;
      out.push_back(line.substr(start, i - start));
    }
  }
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = line.find(delimiter, start);
    if (end == std::string_view::npos) {
      out.push_back(line.substr(start));
      return;
    }
    out.push_back(line.substr(start, end - start));
    start = end + 1;
  }
}

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// A whole field as a number ("1.5", "-2e-3", "+4", "nan", "inf"); false if anything else is in it.
inline bool parse_number(std::string_view field, double& out) {
  field = trim(field);
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);
  if (field.empty()) return false;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), out);
  return ec == std::errc() && end == field.data() + field.size();
}

inline bool parse_integer(std::string_view field, std::int64_t& out) {
  field = trim(field);
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);
  if (field.empty()) return false;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), out);
  return ec == std::errc() && end == field.data() + field.size();
}

inline bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char ca = a[i], cb = b[i];
    if (ca >= 'A' && ca <= 'Z') ca = static_cast<char>(ca - 'A' + 'a');
    if (cb >= 'A' && cb <= 'Z') cb = static_cast<char>(cb - 'A' + 'a');
    if (ca != cb) return false;
  }
  return true;
}

// A field quoted for an error message, cut to a readable length. (Not `quoted`: std::quoted
// would win that name by argument-dependent lookup for a std::string wherever <iomanip> is seen.)
inline std::string quoted_field(std::string_view field) {
  constexpr std::size_t kMax = 40;
  std::string out = "'";
  out += field.size() > kMax ? std::string(field.substr(0, kMax)) + "..." : std::string(field);
  return out + "'";
}

}  // namespace vicinity
