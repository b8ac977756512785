// Args: the command line of one subcommand, checked against the options it declares, so an
// unknown or misspelt option is an error that lists the valid ones rather than being ignored.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "math/Vec3.h"

namespace vicinity {

struct OptionSpec {
  std::string name;  // without dashes; "n" is spelt -n, everything else --name
  bool takes_value;
  std::string help;
};

class Args {
 public:
  // Parses argv[first..]; throws UsageError for unknown options or missing values.
  Args(std::string command, const std::vector<OptionSpec>& specs, int argc, char** argv, int first);

  bool flag(std::string_view name) const { return values_.count(std::string(name)) > 0; }
  std::optional<std::string> value(std::string_view name) const;
  std::optional<double> number(std::string_view name) const;
  std::optional<std::int64_t> integer(std::string_view name) const;
  std::optional<Vec3d> vector(std::string_view name) const;  // "X,Y,Z"
  const std::vector<std::string>& positionals() const { return positionals_; }

  static std::string help_text(const std::vector<OptionSpec>& specs);

 private:
  std::string command_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> positionals_;
};

// --help / -h: main() prints the text to stdout and exits 0.
struct HelpRequest {
  std::string text;
};

// A mistake in how a command was called (exit code 2), as opposed to bad input data (1).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace vicinity
