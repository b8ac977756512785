// JsonBodies: the JSON of the REST API (proto/openapi.yaml) to and from the server's own types.
// Parsing is strict, as for every other input: an unknown member, a wrong type, a number out of
// range or not finite is an InputError whose location names the field ("params.samples",
// "crop.box.min[2]"), which the routes turn into a 400 problem with that `field`.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <utility>
#include <string>

#include "bake/BakeSettings.h"
#include "catalog/SceneCatalog.h"
#include "jobs/JobStore.h"
#include "scene/Crop.h"

namespace vicinity::api {

using Json = nlohmann::ordered_json;

// POST /api/v1/bakes {scene, crop?, params?}. The crop is checked against the scene (attribute
// names), by the caller, once the scene is known.
struct BakeRequestBody {
  std::string scene;
  Crop crop;
  BakeSettings settings;
  std::optional<std::pair<std::size_t, std::size_t>> steps;  // a series' steps first..last (inclusive): one job each
};
BakeRequestBody parse_bake_request(const Json& body);
// POST /api/v1/scenes {path}
std::string parse_scene_request(const Json& body);

// Every member of the params object, as the job will bake them.
Json params_json(const BakeSettings& settings);
// A job as GET /api/v1/bakes/{id} shows it; `now_ms` (Unix ms) for rays/s and the ETA.
Json job_json(const Job& job, std::int64_t now_ms);
Json scene_json(const CatalogScene& scene);
// A series' entry (GET /scenes, /scenes/{series}): its initial step's scene with the series' id,
// and `series` {id, step, steps, follow}; a step's (GET /scenes/{series}@{k}) has `series` too.
Json series_scene_json(const StepCache& series, const CatalogScene& step, bool as_series);
// GET /scenes/{series}/steps.
Json series_steps_json(const StepCache& series);

// Rays per second and seconds left of a running (or finished) job; 0 and negative when unknown.
struct JobRates {
  double rays_per_second = 0;
  double eta_s = -1;
};
JobRates job_rates(const Job& job, std::int64_t now_ms);

// ISO 8601 UTC with milliseconds, "2026-12-13T22:41:36.123Z".
std::string iso_time(std::int64_t unix_ms);

}  // namespace vicinity::api
