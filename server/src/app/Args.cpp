#include "app/Args.h"

#include <cmath>

#include "scene/Fields.h"

namespace vicinity {

namespace {
std::string spelling(const OptionSpec& s) { return (s.name.size() == 1 ? "-" : "--") + s.name; }
}  // namespace

Args::Args(std::string command, const std::vector<OptionSpec>& specs, int argc, char** argv, int first)
    : command_(std::move(command)) {
  for (int i = first; i < argc; ++i) {
    std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h") throw HelpRequest{"options of 'vicinity " + command_ + "':\n" + help_text(specs)};
    if (arg.size() < 2 || arg[0] != '-' || (arg[1] >= '0' && arg[1] <= '9') || arg[1] == '.') {
      positionals_.emplace_back(arg);
      continue;
    }
    arg.remove_prefix(arg[1] == '-' ? 2 : 1);
    std::optional<std::string> inline_value;
    if (const auto eq = arg.find('='); eq != std::string_view::npos) {
      inline_value = std::string(arg.substr(eq + 1));
      arg = arg.substr(0, eq);
    }
    const OptionSpec* spec = nullptr;
    for (const OptionSpec& s : specs)
      if (s.name == arg) spec = &s;
    if (!spec) throw UsageError("unknown option '" + std::string(argv[i]) + "' for 'vicinity " + command_ + "'; options:\n" +
                                help_text(specs));
    if (!spec->takes_value) {
      if (inline_value) throw UsageError(spelling(*spec) + " takes no value");
      values_[spec->name] = "";
    } else if (inline_value) {
      values_[spec->name] = *inline_value;
    } else {
      if (i + 1 >= argc) throw UsageError(spelling(*spec) + " needs a value");
      values_[spec->name] = argv[++i];
    }
  }
}

std::optional<std::string> Args::value(std::string_view name) const {
  const auto it = values_.find(std::string(name));
  return it == values_.end() ? std::nullopt : std::optional<std::string>(it->second);
}

std::optional<double> Args::number(std::string_view name) const {
  const auto v = value(name);
  if (!v) return std::nullopt;
  double out = 0;
  if (!parse_number(*v, out) || !std::isfinite(out))
    throw UsageError("--" + std::string(name) + " must be a finite number, got '" + *v + "'");
  return out;
}

std::optional<std::int64_t> Args::integer(std::string_view name) const {
  const auto v = value(name);
  if (!v) return std::nullopt;
  std::int64_t out = 0;
  if (!parse_integer(*v, out))
    throw UsageError((name.size() == 1 ? "-" : "--") + std::string(name) + " must be an integer, got '" + *v + "'");
  return out;
}

std::optional<Vec3d> Args::vector(std::string_view name) const {
  const auto v = value(name);
  if (!v) return std::nullopt;
  std::vector<std::string_view> parts;
  split_fields(*v, ',', parts);
  Vec3d out;
  if (parts.size() != 3 || !parse_number(parts[0], out.x) || !parse_number(parts[1], out.y) ||
      !parse_number(parts[2], out.z) || !is_finite(out))
    throw UsageError("--" + std::string(name) + " must be X,Y,Z with three finite numbers, got '" + *v + "'");
  return out;
}

std::string Args::help_text(const std::vector<OptionSpec>& specs) {
  std::string out;
  for (const OptionSpec& s : specs) {
    std::string left = "  " + spelling(s) + (s.takes_value ? " VALUE" : "");
    left.resize(std::max<std::size_t>(left.size() + 2, 26), ' ');
    out += left + s.help + "\n";
  }
  return out;
}

}  // namespace vicinity
