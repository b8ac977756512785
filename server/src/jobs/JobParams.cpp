#include "jobs/JobParams.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <vector>

#include "base/InputError.h"
#include "scene/SceneHash.h"

namespace vicinity {

namespace {

std::string f9(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
  return buf;
}
std::string f17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
std::string vec(const Vec3d& v) { return f17(v.x) + "," + f17(v.y) + "," + f17(v.z); }

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t at = s.find(sep, start);
    out.push_back(s.substr(start, at == std::string::npos ? std::string::npos : at - start));
    if (at == std::string::npos) return out;
    start = at + 1;
  }
}

[[noreturn]] void bad(const std::string& field, const std::string& message) {
  throw InputError(InputLocation{"bake params", std::nullopt, std::nullopt, field}, message);
}

double parse_double(const std::string& field, const std::string& text) {
  // strtod, not from_chars: it reads what %.17g prints, including inf and nan (which validate() rejects).
  if (text.empty() || text.find_first_of(" \t") != std::string::npos) bad(field, "expected a number, got '" + text + "'");
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) bad(field, "expected a number, got '" + text + "'");
  return v;
}
float parse_float(const std::string& field, const std::string& text) {
  return static_cast<float>(parse_double(field, text));
}
template <class Int>
Int parse_int(const std::string& field, const std::string& text) {
  Int v{};
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) bad(field, "expected an integer, got '" + text + "'");
  return v;
}
Vec3d parse_vec(const std::string& field, const std::string& text) {
  const auto parts = split(text, ',');
  if (parts.size() != 3) bad(field, "expected X,Y,Z, got '" + text + "'");
  return {parse_double(field, parts[0]), parse_double(field, parts[1]), parse_double(field, parts[2])};
}

constexpr const char* kKeys[] = {"resolution", "samples", "seed", "background", "gamma", "max_distance",
                                 "adaptive", "probe", "inside", "light"};

}  // namespace

std::string canonical_params(const BakeSettings& s) {
  std::string out = "resolution=" + std::to_string(s.resolution) + " samples=" + std::to_string(s.samples) +
                    " seed=" + std::to_string(s.seed);
  out += s.background.sky ? " background=sky:" + vec(s.background.up) + ":" + f9(s.background.top) + ":" + f9(s.background.bottom)
                          : " background=uniform:" + f9(s.background.uniform);
  out += " gamma=" + f9(s.gamma);
  out += " max_distance=" + (s.max_distance ? f9(*s.max_distance) : std::string("none"));
  out += " adaptive=" + (s.adaptive_tolerance > 0.f ? f9(s.adaptive_tolerance) + ":" + std::to_string(s.adaptive_min) : std::string("off"));
  out += " probe=" + std::to_string(s.hidden_probe);
  out += " inside=" + std::string(s.inside_test == InsideTest::exact ? "exact"
                                  : s.inside_test == InsideTest::off ? "off"
                                                                     : "back-faces:" + f9(s.back_face_fraction));
  out += " light=" + (s.light ? vec(s.light->direction) + ":" + f9(s.light->intensity) : std::string("none"));
  return out;
}

BakeSettings parse_params(const std::string& text) {
  std::map<std::string, std::string> values;
  for (const std::string& item : split(text, ' ')) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos) bad(item, "expected key=value");
    const std::string key = item.substr(0, eq);
    bool known = false;
    for (const char* k : kKeys) known = known || key == k;
    if (!known) bad(key, "unknown parameter");
    if (!values.emplace(key, item.substr(eq + 1)).second) bad(key, "given twice");
  }
  for (const char* k : kKeys)
    if (!values.count(k)) bad(k, "missing");

  BakeSettings s;
  s.resolution = parse_int<int>("resolution", values["resolution"]);
  s.samples = parse_int<int>("samples", values["samples"]);
  s.seed = parse_int<std::uint64_t>("seed", values["seed"]);
  const auto bg = split(values["background"], ':');
  if (bg.size() == 2 && bg[0] == "uniform") {
    s.background.uniform = parse_float("background", bg[1]);
  } else if (bg.size() == 4 && bg[0] == "sky") {
    s.background.sky = true;
    s.background.up = parse_vec("background", bg[1]);
    s.background.top = parse_float("background", bg[2]);
    s.background.bottom = parse_float("background", bg[3]);
  } else {
    bad("background", "expected uniform:L or sky:X,Y,Z:TOP:BOTTOM, got '" + values["background"] + "'");
  }
  s.gamma = parse_float("gamma", values["gamma"]);
  if (values["max_distance"] != "none") s.max_distance = parse_float("max_distance", values["max_distance"]);
  if (values["adaptive"] != "off") {
    const auto a = split(values["adaptive"], ':');
    if (a.size() != 2) bad("adaptive", "expected off or TOLERANCE:MIN, got '" + values["adaptive"] + "'");
    s.adaptive_tolerance = parse_float("adaptive", a[0]);
    s.adaptive_min = parse_int<int>("adaptive", a[1]);
    if (!(s.adaptive_tolerance > 0.f)) bad("adaptive", "tolerance must be positive (or adaptive=off)");
  }
  s.hidden_probe = parse_int<int>("probe", values["probe"]);
  const std::string& inside = values["inside"];
  if (inside == "exact") s.inside_test = InsideTest::exact;
  else if (inside == "off") s.inside_test = InsideTest::off;
  else if (inside.starts_with("back-faces:")) {
    s.inside_test = InsideTest::back_faces;
    s.back_face_fraction = parse_float("inside", inside.substr(11));
  } else bad("inside", "expected exact, off or back-faces:FRACTION, got '" + inside + "'");
  if (values["light"] != "none") {
    const auto l = split(values["light"], ':');
    if (l.size() != 2) bad("light", "expected none or X,Y,Z:INTENSITY, got '" + values["light"] + "'");
    s.light = BakedLight{parse_vec("light", l[0]), parse_float("light", l[1])};
  }
  if (const std::string problem = s.validate(); !problem.empty()) throw InputError("bake params: " + problem);
  return s;
}

Crop parse_crop(const std::string& description) {
  Crop crop;
  if (description == "all") return crop;
  const auto fail = [&] { bad("crop", "not a crop description: '" + description + "'"); };
  std::string rest = description;
  if (rest.starts_with("box ")) {
    const std::size_t end = rest.find("; ");
    const std::string box = rest.substr(4, end == std::string::npos ? std::string::npos : end - 4);
    const std::size_t dots = box.find("..");
    if (dots == std::string::npos) fail();
    crop.box = Bounds3d{parse_vec("crop", box.substr(0, dots)), parse_vec("crop", box.substr(dots + 2))};
    rest = end == std::string::npos ? "" : rest.substr(end + 2);
  }
  if (!rest.empty() && rest.ends_with("}")) {
    // "attribute NAME in {A,B,C}": the labels of a categorical attribute.
    const std::size_t in = rest.rfind(" in {");
    if (!rest.starts_with("attribute ") || in == std::string::npos || in < 10) fail();
    AttributeRange labels;
    labels.name = rest.substr(10, in - 10);
    labels.labels = split(rest.substr(in + 5, rest.size() - in - 6), ',');
    crop.attribute = labels;
  } else if (!rest.empty()) {
    // "attribute NAME in [lo, hi]": the name is everything up to the last " in [".
    const std::size_t in = rest.rfind(" in [");
    if (!rest.starts_with("attribute ") || in == std::string::npos || in < 10 || !rest.ends_with("]")) fail();
    const auto range = split(rest.substr(in + 5, rest.size() - in - 6), ',');
    if (range.size() != 2 || !range[1].starts_with(" ")) fail();
    crop.attribute = AttributeRange{rest.substr(10, in - 10), parse_float("crop", range[0]), parse_float("crop", range[1].substr(1))};
  }
  if (crop.empty() || describe(crop) != description) fail();
  return crop;
}

}  // namespace vicinity
