#include "app/CropArgs.h"

#include <algorithm>
#include <cmath>

#include "scene/Fields.h"

namespace vicinity {

const std::vector<OptionSpec>& crop_option_specs() {
  static const std::vector<OptionSpec> specs = {
      {"crop-box", true, "X0,Y0,Z0,X1,Y1,Z1: keep particles whose centre is inside"},
      {"crop-attribute", true, "NAME:LO:HI: keep particles with LO <= NAME <= HI; NAME:A,B,C: those whose categorical NAME is one of these labels"},
  };
  return specs;
}

std::vector<double> numbers_arg(const std::string& name, const std::string& text, std::size_t count, char delimiter) {
  std::vector<std::string_view> parts;
  split_fields(text, delimiter, parts);
  std::vector<double> out(parts.size());
  bool ok = parts.size() == count;
  for (std::size_t i = 0; ok && i < parts.size(); ++i) ok = parse_number(parts[i], out[i]) && std::isfinite(out[i]);
  if (!ok) throw UsageError("--" + name + " needs " + std::to_string(count) + " numbers separated by '" + delimiter + "', got '" + text + "'");
  return out;
}

Crop crop_from(const Args& args) {
  Crop crop;
  if (const auto box = args.value("crop-box")) {
    const auto v = numbers_arg("crop-box", *box, 6);
    crop.box = Bounds3d({v[0], v[1], v[2]}, {v[3], v[4], v[5]});
  }
  if (const auto range = args.value("crop-attribute")) {
    const std::size_t first = range->find(':'), last = range->rfind(':');
    std::vector<std::string_view> parts;
    if (first != std::string::npos) split_fields(std::string_view(*range).substr(first + 1), ',', parts);
    double ignored = 0;
    const bool numbers_only = std::all_of(parts.begin(), parts.end(), [&](std::string_view p) { return parse_number(p, ignored); });
    // NAME:A,B,C (labels are not all numbers: "index:2" is a range missing its HI)
    if (first != std::string::npos && first == last && first > 0 && !numbers_only) {
      AttributeRange labels;
      labels.name = range->substr(0, first);
      for (std::string_view p : parts) {
        if (trim(p).empty()) throw UsageError("--crop-attribute NAME:A,B,C has an empty label in '" + *range + "'");
        labels.labels.emplace_back(trim(p));
      }
      crop.attribute = labels;
      return crop;
    }
    if (first == std::string::npos || first == last)
      throw UsageError("--crop-attribute needs NAME:LO:HI or NAME:LABEL,LABEL,..., got '" + *range + "'");
    const auto v = numbers_arg("crop-attribute", range->substr(first + 1), 2, ':');
    crop.attribute = AttributeRange{range->substr(0, first), static_cast<float>(v[0]), static_cast<float>(v[1])};
  }
  return crop;
}

}  // namespace vicinity
