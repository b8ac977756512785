#include "api/JsonBodies.h"

#include <charconv>
#include <cmath>
#include <ctime>
#include <initializer_list>
#include <limits>
#include <set>

#include "base/InputError.h"
#include "catalog/StepCache.h"
#include "jobs/JobParams.h"

namespace vicinity::api {

namespace {

constexpr std::int64_t kMaxJsonInteger = std::int64_t{1} << 53;

[[noreturn]] void fail(const std::string& field, const std::string& message) {
  throw InputError(InputLocation{"request body", std::nullopt, std::nullopt, field}, message);
}

const char* type_name(const Json& v) {
  if (v.is_number()) return "a number";
  return v.type_name();
}

// Reads the members of one JSON object, refusing any it was not asked for.
class ObjectReader {
 public:
  ObjectReader(const Json& value, std::string path) : value_(value), path_(std::move(path)) {
    if (!value.is_object()) fail(path_.empty() ? "body" : path_, std::string("must be an object, got ") + type_name(value));
  }
  // The member, or null when it is absent. JSON null is refused: leave a member out for its
  // default (only nullable() members take null, meaning "none").
  const Json* get(const char* key) {
    const Json* v = nullable(key);
    if (!v && value_.contains(key)) fail(field(key), "must not be null (leave it out for the default)");
    return v;
  }
  // The member, or null when it is absent or JSON null.
  const Json* nullable(const char* key) {
    known_.insert(key);
    const auto it = value_.find(key);
    return it == value_.end() || it->is_null() ? nullptr : &*it;
  }
  const Json& required(const char* key) {
    const Json* v = get(key);
    if (!v) fail(field(key), "is required");
    return *v;
  }
  std::string field(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  void finish() const {
    for (const auto& [key, v] : value_.items()) {
      if (known_.count(key)) continue;
      std::string expected;
      for (const auto& k : known_) expected += (expected.empty() ? "" : ", ") + k;
      fail(field(key), "unknown member (this object takes: " + expected + ")");
    }
  }

 private:
  const Json& value_;
  std::string path_;
  std::set<std::string> known_;
};

std::int64_t integer(const Json& v, const std::string& field, std::int64_t lo, std::int64_t hi) {
  if (!v.is_number_integer()) fail(field, std::string("must be an integer, got ") + type_name(v));
  if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
    fail(field, "must be " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + std::to_string(v.get<std::uint64_t>()));
  const std::int64_t n = v.get<std::int64_t>();
  if (n < lo || n > hi) fail(field, "must be " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + std::to_string(n));
  return n;
}

double number(const Json& v, const std::string& field) {
  if (!v.is_number()) fail(field, std::string("must be a number, got ") + type_name(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(field, "must be a finite number");
  return d;
}

// A float setting: finite also once rounded to float.
float single(const Json& v, const std::string& field) {
  const double d = number(v, field);
  if (std::abs(d) > std::numeric_limits<float>::max()) fail(field, "is out of range");
  return static_cast<float>(d);
}

float positive(const Json& v, const std::string& field) {
  const float f = single(v, field);
  if (!(f > 0.f)) fail(field, "must be > 0");
  return f;
}

float non_negative(const Json& v, const std::string& field) {
  const float f = single(v, field);
  if (!(f >= 0.f)) fail(field, "must be >= 0");
  return f;
}

Vec3d vec3(const Json& v, const std::string& field) {
  if (!v.is_array() || v.size() != 3) fail(field, "must be an array of 3 numbers");
  return {number(v[0], field + "[0]"), number(v[1], field + "[1]"), number(v[2], field + "[2]")};
}

std::string text(const Json& v, const std::string& field) {
  if (!v.is_string()) fail(field, std::string("must be a string, got ") + type_name(v));
  return v.get<std::string>();
}

Background parse_background(const Json& v, const std::string& path) {
  ObjectReader r(v, path);
  const std::string kind = text(r.required("kind"), r.field("kind"));
  Background b;
  if (kind == "uniform") {
    if (const Json* value = r.get("value")) b.uniform = non_negative(*value, r.field("value"));
  } else if (kind == "sky") {
    b.sky = true;
    if (const Json* up = r.get("up")) b.up = vec3(*up, r.field("up"));
    if (!(length(b.up) > 0)) fail(r.field("up"), "must be a non-zero vector");
    b.up = normalize(b.up);
    if (const Json* top = r.get("top")) b.top = non_negative(*top, r.field("top"));
    if (const Json* bottom = r.get("bottom")) b.bottom = non_negative(*bottom, r.field("bottom"));
  } else {
    fail(r.field("kind"), "must be \"uniform\" or \"sky\", got \"" + kind + "\"");
  }
  r.finish();
  return b;
}

BakeSettings parse_params(const Json& v) {
  BakeSettings s;
  ObjectReader r(v, "params");
  if (const Json* x = r.get("resolution")) s.resolution = static_cast<int>(integer(*x, r.field("resolution"), 1, 64));
  if (const Json* x = r.get("samples")) s.samples = static_cast<int>(integer(*x, r.field("samples"), 1, 65536));
  // At most 2^53: a JSON client (a browser) cannot write a larger integer exactly.
  if (const Json* x = r.get("seed")) s.seed = static_cast<std::uint64_t>(integer(*x, r.field("seed"), 0, kMaxJsonInteger));
  if (const Json* x = r.get("background")) s.background = parse_background(*x, r.field("background"));
  if (const Json* x = r.get("gamma")) s.gamma = positive(*x, r.field("gamma"));
  if (const Json* x = r.nullable("max_distance")) s.max_distance = positive(*x, r.field("max_distance"));
  if (const Json* x = r.get("hidden_probe")) s.hidden_probe = static_cast<int>(integer(*x, r.field("hidden_probe"), 0, 64));
  if (const Json* x = r.nullable("adaptive")) {
    ObjectReader a(*x, r.field("adaptive"));
    s.adaptive_tolerance = positive(a.required("tolerance"), a.field("tolerance"));
    if (const Json* m = a.get("min_samples"))
      s.adaptive_min = static_cast<int>(integer(*m, a.field("min_samples"), 2, s.samples));
    else if (s.adaptive_min > s.samples)
      fail(a.field("min_samples"), "defaults to 16, more than the samples per texel: give it (2..samples)");
    a.finish();
  }
  if (const Json* x = r.get("inside")) {
    const std::string inside = text(*x, r.field("inside"));
    if (inside == "exact") s.inside_test = InsideTest::exact;
    else if (inside == "back-faces") s.inside_test = InsideTest::back_faces;
    else if (inside == "off") s.inside_test = InsideTest::off;
    else fail(r.field("inside"), "must be \"exact\", \"back-faces\" or \"off\", got \"" + inside + "\"");
  }
  if (const Json* x = r.get("back_face_fraction")) {
    s.back_face_fraction = positive(*x, r.field("back_face_fraction"));
    if (s.back_face_fraction > 1.f) fail(r.field("back_face_fraction"), "must be in (0, 1]");
  }
  if (const Json* x = r.nullable("light")) {
    ObjectReader l(*x, r.field("light"));
    BakedLight light;
    light.direction = vec3(l.required("direction"), l.field("direction"));
    if (!(length(light.direction) > 0) || !std::isfinite(length(light.direction)))
      fail(l.field("direction"), "must be a finite, non-zero vector");
    if (const Json* i = l.get("intensity")) light.intensity = non_negative(*i, l.field("intensity"));
    l.finish();
    s.light = light;
  }
  r.finish();
  // Combinations the members above cannot see alone (e.g. adaptive with the back-face test).
  if (const std::string problem = s.validate(); !problem.empty()) fail("params", problem);
  return s;
}

Crop parse_crop_json(const Json& v) {
  Crop c;
  ObjectReader r(v, "crop");
  if (const Json* box = r.get("box")) {
    ObjectReader b(*box, r.field("box"));
    const Vec3d lo = vec3(b.required("min"), b.field("min")), hi = vec3(b.required("max"), b.field("max"));
    if (!(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z)) fail(r.field("box"), "min must be <= max on every axis");
    b.finish();
    c.box = Bounds3d(lo, hi);
  }
  if (const Json* attribute = r.get("attribute")) {
    ObjectReader a(*attribute, r.field("attribute"));
    AttributeRange range;
    range.name = text(a.required("name"), a.field("name"));
    if (const Json* labels = a.get("labels")) {  // a categorical attribute's labels, instead of min/max
      if (!labels->is_array() || labels->empty()) fail(a.field("labels"), "must be a non-empty array of strings");
      for (std::size_t i = 0; i < labels->size(); ++i) {
        range.labels.push_back(text((*labels)[i], a.field("labels") + "[" + std::to_string(i) + "]"));
        if (range.labels.back().empty() || range.labels.back().find(',') != std::string::npos)
          fail(a.field("labels") + "[" + std::to_string(i) + "]", "must be a non-empty label without ','");
      }
      if (a.get("min") || a.get("max")) fail(r.field("attribute"), "takes labels or min and max, not both");
      a.finish();
      c.attribute = range;
      r.finish();
      return c;
    }
    range.lo = single(a.required("min"), a.field("min"));
    range.hi = single(a.required("max"), a.field("max"));
    if (!(range.lo <= range.hi)) fail(r.field("attribute"), "min must be <= max");
    a.finish();
    c.attribute = range;
  }
  r.finish();
  return c;
}

// Shortest decimal that reads back as the same float, so 2.2f shows as 2.2, not 2.2000000476837158.
double shortest(float f) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, f);
  double d = f;
  if (ec == std::errc()) std::from_chars(buf, end, d);
  return d;
}

Json vec_json(const Vec3d& v) { return Json::array({v.x, v.y, v.z}); }

}  // namespace

BakeRequestBody parse_bake_request(const Json& body) {
  BakeRequestBody request;
  ObjectReader r(body, "");
  request.scene = text(r.required("scene"), "scene");
  if (request.scene.empty()) fail("scene", "must not be empty");
  if (const Json* crop = r.get("crop")) request.crop = parse_crop_json(*crop);
  if (const Json* params = r.get("params")) request.settings = parse_params(*params);
  if (const Json* steps = r.get("steps")) {
    ObjectReader range(*steps, "steps");
    const auto first = static_cast<std::size_t>(integer(range.required("first"), "steps.first", 0, std::int64_t{1} << 40));
    const auto last = static_cast<std::size_t>(integer(range.required("last"), "steps.last", 0, std::int64_t{1} << 40));
    range.finish();
    if (last < first) fail("steps.last", "must be at least steps.first");
    request.steps = std::pair{first, last};
  }
  r.finish();
  return request;
}

std::string parse_scene_request(const Json& body) {
  ObjectReader r(body, "");
  std::string path = text(r.required("path"), "path");
  r.finish();
  return path;
}

Json params_json(const BakeSettings& s) {
  Json p;
  p["resolution"] = s.resolution;
  p["samples"] = s.samples;
  p["seed"] = s.seed;
  if (s.background.sky)
    p["background"] = {{"kind", "sky"},
                       {"up", vec_json(s.background.up)},
                       {"top", shortest(s.background.top)},
                       {"bottom", shortest(s.background.bottom)}};
  else
    p["background"] = {{"kind", "uniform"}, {"value", shortest(s.background.uniform)}};
  p["gamma"] = shortest(s.gamma);
  p["max_distance"] = s.max_distance ? Json(shortest(*s.max_distance)) : Json(nullptr);
  p["adaptive"] = s.adaptive_tolerance > 0.f
                      ? Json{{"tolerance", shortest(s.adaptive_tolerance)}, {"min_samples", s.adaptive_min}}
                      : Json(nullptr);
  p["hidden_probe"] = s.hidden_probe;
  p["inside"] = s.inside_test == InsideTest::exact ? "exact" : s.inside_test == InsideTest::off ? "off" : "back-faces";
  p["back_face_fraction"] = shortest(s.back_face_fraction);
  p["light"] = s.light ? Json{{"direction", vec_json(s.light->direction)}, {"intensity", shortest(s.light->intensity)}}
                       : Json(nullptr);
  return p;
}

JobRates job_rates(const Job& job, std::int64_t now_ms) {
  JobRates rates;
  if (!job.started_ms) return rates;
  const std::int64_t end_ms = job.finished_ms.value_or(now_ms);
  const double seconds = static_cast<double>(end_ms - *job.started_ms) / 1000.0;
  if (seconds > 0) rates.rays_per_second = static_cast<double>(job.rays) / seconds;
  if (job.state == JobState::running && job.progress > 0 && seconds > 0)
    rates.eta_s = seconds * (1.0 - job.progress) / job.progress;
  if (job.state == JobState::done) rates.eta_s = 0;
  return rates;
}

std::string iso_time(std::int64_t unix_ms) {
  const std::time_t seconds = static_cast<std::time_t>(unix_ms / 1000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char buf[40];
  const std::size_t n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &utc);
  std::snprintf(buf + n, sizeof buf - n, ".%03dZ", static_cast<int>(unix_ms % 1000));
  return buf;
}

Json job_json(const Job& job, std::int64_t now_ms) {
  const std::string url = "/api/v1/bakes/" + job.id;
  const JobRates rates = job_rates(job, now_ms);
  Json j;
  j["id"] = job.id;
  j["url"] = url;
  if (job.state == JobState::done) j["result_url"] = url + "/result";
  j["scene"] = job.scene;
  j["crop"] = job.crop;
  j["params"] = params_json(vicinity::parse_params(job.params));
  j["key"] = job.key;
  j["state"] = to_string(job.state);
  j["progress"] = job.progress;
  j["particles_done"] = job.particles_done;
  j["rays"] = job.rays;
  j["rays_per_second"] = rates.rays_per_second;
  j["eta_s"] = rates.eta_s >= 0 ? Json(rates.eta_s) : Json(nullptr);
  j["error"] = job.error;
  j["cancel_requested"] = job.cancel_requested;
  j["created"] = iso_time(job.created_ms);
  j["started"] = job.started_ms ? Json(iso_time(*job.started_ms)) : Json(nullptr);
  j["finished"] = job.finished_ms ? Json(iso_time(*job.finished_ms)) : Json(nullptr);
  return j;
}

Json scene_json(const CatalogScene& s) {
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(s.hash));
  const Bounds3d& b = s.scene.bounds();
  const bool finite_bounds = is_finite(b.lo) && is_finite(b.hi);
  Json j;
  j["id"] = s.id;
  j["source"] = s.source.string();
  j["format"] = s.scene.format();
  j["count"] = s.scene.size();
  j["hash"] = hash;
  j["bounds"] = {{"min", vec_json(finite_bounds ? b.lo : Vec3d{})}, {"max", vec_json(finite_bounds ? b.hi : Vec3d{})}};
  Json attributes = Json::array();
  for (const auto& [name, stats] : s.stats.attributes) {
    Json a = {{"name", name}, {"min", stats.min}, {"max", stats.max}};
    const Attribute* attribute = s.scene.find_attribute(name);
    if (attribute && attribute->categorical()) a["labels"] = attribute->labels;
    attributes.push_back(std::move(a));
  }
  j["attributes"] = std::move(attributes);
  Json textures = {{"available", s.textures != nullptr},
                   {"crop", s.textures ? s.textures->crop_key() : ""},
                   {"resolution", s.textures ? s.textures->resolution() : 0}};
  j["textures"] = std::move(textures);
  const std::string warning = radius_warning(s.stats.overlaps);
  j["radius_warning"] = warning.empty() ? Json(nullptr) : Json(warning);
  return j;
}

Json series_scene_json(const StepCache& series, const CatalogScene& step, bool as_series) {
  Json j = scene_json(step);
  if (as_series) j["id"] = series.id();
  j["series"] = {{"id", series.id()},
                 {"step", step.step ? step.step->index : 0},
                 {"steps", series.size()},
                 {"follow", series.config().follow}};
  return j;
}

Json series_steps_json(const StepCache& series) {
  const SceneSeries& s = series.series();
  Json steps = Json::array();
  const std::vector<StepInfo> infos = s.steps();
  for (std::size_t k = 0; k < infos.size(); ++k) {
    const StepInfo& info = infos[k];
    steps.push_back({{"index", k},
                     {"scene", StepCache::step_id(series.id(), k)},
                     {"timestep", info.timestep ? Json(*info.timestep) : Json(nullptr)},
                     {"time", info.time ? Json(*info.time) : Json(nullptr)},
                     {"count", info.count ? Json(*info.count) : Json(nullptr)},
                     {"file", s.file_of(info)}});
  }
  return {{"series", series.id()}, {"source", s.source()}, {"follow", series.config().follow},
          {"steps", std::move(steps)}, {"problems", s.problems()}};
}

}  // namespace vicinity::api
