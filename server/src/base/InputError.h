// InputError: the one exception type for errors a user can cause (bad files, options, requests).
// It carries where the problem is (file, line or byte offset, field) so every entry point turns it
// into one line of the same shape: "FILE:LINE: field 'x': message" (compiler style).
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace vicinity {

// Where in an input something went wrong. Text formats give a 1-based line, binary ones a byte offset.
struct InputLocation {
  std::string file;
  std::optional<std::uint64_t> line;
  std::optional<std::uint64_t> byte_offset;
  std::string field;

  static InputLocation at_line(std::string file, std::uint64_t line, std::string field = {}) {
    return {std::move(file), line, std::nullopt, std::move(field)};
  }
  static InputLocation at_byte(std::string file, std::uint64_t offset, std::string field = {}) {
    return {std::move(file), std::nullopt, offset, std::move(field)};
  }
};

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  InputError(const InputLocation& where, const std::string& message)
      : std::runtime_error(format(where, message)), where_(where) {}

  const std::optional<InputLocation>& where() const { return where_; }

  static std::string format(const InputLocation& where, const std::string& message) {
    std::string out = where.file;
    if (where.line) out += ":" + std::to_string(*where.line);
    if (where.byte_offset) out += ": byte " + std::to_string(*where.byte_offset);
    out += ": ";
    if (!where.field.empty()) out += "field '" + where.field + "': ";
    return out + message;
  }

 private:
  std::optional<InputLocation> where_;
};

}  // namespace vicinity
