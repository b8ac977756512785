#include "api/RestApi.h"

#include <cstdio>
#include <set>
#include <string_view>

#include "api/JsonBodies.h"
#include "catalog/StepCache.h"

namespace vicinity::api {

namespace {

constexpr std::string_view kPrefix = "/api/v1";

std::int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

HttpResponse json_response(unsigned status, const Json& body) {
  HttpResponse r;
  r.status = status;
  r.body = dump_json(body);
  return r;
}

HttpResponse not_allowed(const HttpRequest& request, const char* allow) {
  HttpResponse r = problem(405, std::string(to_string(request.method)) + " is not allowed on " + request.path +
                                    " (allowed: " + allow + ")");
  r.headers.emplace_back("allow", allow);
  return r;
}

// The body of a POST: JSON by its content type, within the size limit, parsed.
Json json_body(const HttpRequest& request) {
  const std::string_view type = std::string_view(request.content_type).substr(0, request.content_type.find(';'));
  std::string media(type);
  while (!media.empty() && media.back() == ' ') media.pop_back();
  for (char& c : media) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (media != "application/json") {
    throw InputError(InputLocation{"request", std::nullopt, std::nullopt, "content-type"},
                     "the body must be application/json, got '" + request.content_type + "'");
  }
  if (request.body.size() > RestApi::kMaxBodyBytes)
    throw InputError(InputLocation{"request", std::nullopt, std::nullopt, "body"}, "is larger than 65536 bytes");
  // A member given twice is refused: which one a reader takes is not defined (RFC 8259), so
  // another reader (a proxy, a log) may see another request than this server does.
  std::vector<std::set<std::string>> keys;  // the members of each open object
  std::string repeated;
  const Json::parser_callback_t check = [&](int, Json::parse_event_t event, Json& parsed) {
    if (event == Json::parse_event_t::object_start) keys.emplace_back();
    else if (event == Json::parse_event_t::object_end && !keys.empty()) keys.pop_back();
    else if (event == Json::parse_event_t::key && !keys.empty() && !keys.back().insert(parsed.get<std::string>()).second &&
             repeated.empty())
      repeated = parsed.get<std::string>();
    return true;
  };
  try {
    Json body = Json::parse(request.body, check);
    if (!repeated.empty())
      throw InputError(InputLocation{"request body", std::nullopt, std::nullopt, repeated},
                       "is given twice (an object member must be unique)");
    return body;
  } catch (const Json::parse_error& e) {
    throw InputError(InputLocation{"request body", std::nullopt, e.byte, "body"},
                     std::string("malformed JSON: ") + e.what());
  } catch (const Json::exception& e) {  // e.g. a number beyond the range of a double (1e999)
    throw InputError(InputLocation{"request body", std::nullopt, std::nullopt, "body"}, std::string("bad JSON: ") + e.what());
  }
}

std::string field_of(const InputError& e) { return e.where() ? e.where()->field : std::string(); }

}  // namespace

RestApi::RestApi(SceneCatalog& scenes, JobStore& jobs, std::function<void()> job_submitted)
    : scenes_(scenes), jobs_(jobs), job_submitted_(std::move(job_submitted)) {}

HttpResponse RestApi::handle(const HttpRequest& request) const {
  try {
    return route(request);
  } catch (const DataPathError& e) {
    return problem(403, e.what(), field_of(e));
  } catch (const FileMissing& e) {
    return problem(404, e.what(), field_of(e));
  } catch (const JobNotFound& e) {
    return problem(404, e.what(), "id");
  } catch (const JobStateError& e) {
    return problem(409, e.what());
  } catch (const QueueFullError& e) {
    HttpResponse r = problem(429, e.what());
    r.headers.emplace_back("retry-after", "5");
    return r;
  } catch (const InputError& e) {
    const std::string field = field_of(e);
    if (field == "content-type") return problem(415, e.what(), field);
    if (field == "body" && request.body.size() > kMaxBodyBytes) return problem(413, e.what(), field);
    return problem(400, e.what(), field);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vicinity serve: %s %s: %s\n", to_string(request.method), request.path.c_str(), e.what());
    return problem(500, std::string("internal error: ") + e.what());
  }
}

HttpResponse RestApi::route(const HttpRequest& request) const {
  const std::string& path = request.path;
  if (path.compare(0, kPrefix.size(), kPrefix) != 0 || (path.size() > kPrefix.size() && path[kPrefix.size()] != '/'))
    return problem(404, "no such API endpoint: " + path + " (the API is under /api/v1/)");
  std::vector<std::string> parts;  // the segments after /api/v1
  for (std::size_t at = kPrefix.size(); at < path.size();) {
    const std::size_t next = path.find('/', at + 1);
    parts.push_back(path.substr(at + 1, next == std::string::npos ? std::string::npos : next - at - 1));
    at = next == std::string::npos ? path.size() : next;
  }
  // No trailing-slash aliases: "/scenes/" is not "/scenes". (libwebsockets also drops some
  // encoded control characters, so "/scenes/%0A" arrives as "/scenes/": it must not list scenes.)
  const Method m = request.method;
  const auto is = [&](std::initializer_list<std::string_view> pattern) {
    if (parts.size() != pattern.size()) return false;
    std::size_t i = 0;
    for (const std::string_view p : pattern) {
      if (p != "*" && parts[i] != p) return false;
      if (p == "*" && parts[i].empty()) return false;
      ++i;
    }
    return true;
  };
  if (is({"health"})) return m == Method::get ? health() : not_allowed(request, "GET");
  if (is({"scenes"})) {
    if (m == Method::get) return scenes_list();
    return m == Method::post ? scene_load(request) : not_allowed(request, "GET, POST");
  }
  if (is({"scenes", "*"})) return m == Method::get ? scene_get(parts[1]) : not_allowed(request, "GET");
  if (is({"scenes", "*", "steps"})) return m == Method::get ? scene_steps(parts[1]) : not_allowed(request, "GET");
  if (is({"data"})) return m == Method::get ? data_list() : not_allowed(request, "GET");
  if (is({"bakes"})) {
    if (m == Method::get) return bakes_list(request);
    return m == Method::post ? bake_submit(request) : not_allowed(request, "GET, POST");
  }
  if (is({"bakes", "*"})) {
    if (m == Method::get) return bake_get(parts[1]);
    return m == Method::del ? bake_cancel(parts[1]) : not_allowed(request, "GET, DELETE");
  }
  if (is({"bakes", "*", "result"})) return m == Method::get ? bake_result(parts[1]) : not_allowed(request, "GET");
  return problem(404, "no such API endpoint: " + path);
}

HttpResponse RestApi::health() const {
  const double uptime = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  return json_response(200, {{"status", "ok"},
                             {"server", "vicinity serve"},
                             {"uptime_s", uptime},
                             {"scenes", scenes_.size()},
                             {"bakes", {{"queued", jobs_.list(JobState::queued).size()},
                                        {"running", jobs_.list(JobState::running).size()}}}});
}

HttpResponse RestApi::scenes_list() const {
  Json list = Json::array();
  for (const auto& series : scenes_.series_list())  // a series' initial step stays loaded: no parse here
    list.push_back(series_scene_json(*series, *series->get(series->initial_step()), true));
  for (const auto& s : scenes_.list()) list.push_back(scene_json(*s));
  return json_response(200, {{"scenes", std::move(list)}});
}

HttpResponse RestApi::scene_get(const std::string& id) const {
  const auto s = scenes_.find(id);  // a series' step loads here (on this worker) when no one holds it
  if (!s) return problem(404, "no scene '" + id + "' on this server (GET /api/v1/scenes lists them)", "id");
  if (const auto series = scenes_.series_of(*s)) return json_response(200, series_scene_json(*series, *s, id == series->id()));
  return json_response(200, scene_json(*s));
}

HttpResponse RestApi::scene_steps(const std::string& id) const {
  const auto series = scenes_.series(id);
  if (!series) {
    if (scenes_.find(id)) return problem(404, "scene '" + id + "' is not a series of timesteps", "id");
    return problem(404, "no scene '" + id + "' on this server (GET /api/v1/scenes lists them)", "id");
  }
  return json_response(200, series_steps_json(*series));
}

HttpResponse RestApi::scene_load(const HttpRequest& request) const {
  const std::string path = parse_scene_request(json_body(request));
  SceneCatalog::Loaded loaded;
  try {
    loaded = scenes_.load_data_file(path);
  } catch (const DataPathError&) {
    throw;
  } catch (const FileMissing&) {
    throw;
  } catch (const InputError& e) {
    // The loader's message names the file and line; the request's field is the path.
    throw InputError(InputLocation{"request body", std::nullopt, std::nullopt, "path"}, e.what());
  }
  HttpResponse r = json_response(loaded.created ? 201 : 200, scene_json(*loaded.scene));
  r.headers.emplace_back("location", std::string(kPrefix) + "/scenes/" + loaded.scene->id);
  return r;
}

HttpResponse RestApi::data_list() const {
  Json files = Json::array();
  for (const DataFile& f : scenes_.data_files())
    files.push_back({{"path", f.path}, {"bytes", f.bytes}, {"scene", f.scene.empty() ? Json(nullptr) : Json(f.scene)}});
  return json_response(200, {{"files", std::move(files)}});
}

HttpResponse RestApi::bakes_list(const HttpRequest& request) const {
  std::optional<JobState> state;
  if (const auto it = request.query.find("state"); it != request.query.end()) {
    state = job_state_from(it->second);
    if (!state)
      return problem(400, "state must be queued, running, done, failed or cancelled, got '" + it->second + "'", "state");
  }
  const std::int64_t now = now_ms();
  Json list = Json::array();
  for (const Job& job : jobs_.list(state)) list.push_back(job_json(job, now));
  return json_response(200, {{"bakes", std::move(list)}});
}

std::optional<HttpResponse> RestApi::crop_problem(const CatalogScene& scene, const Crop& crop) const {
  if (crop.attribute && !scene.scene.find_attribute(crop.attribute->name))
    return problem(400, "the scene has no attribute '" + crop.attribute->name + "'", "crop.attribute.name");
  if (crop.attribute && !crop.attribute->labels.empty()) {
    const Attribute* a = scene.scene.find_attribute(crop.attribute->name);
    if (!a->categorical())
      return problem(400, "attribute '" + a->name + "' is numeric: crop it by min and max", "crop.attribute.labels");
    for (const std::string& label : crop.attribute->labels)
      if (a->label_index(label) < 0)
        return problem(400, "attribute '" + a->name + "' has no label '" + label + "'", "crop.attribute.labels");
  }
  if (select(scene.scene, crop).size() == 0)
    return problem(400, scene.step ? "selects no particle of step " + std::to_string(scene.step->index) : "selects no particle of the scene",
                   "crop");
  return std::nullopt;
}

JobStore::Submitted RestApi::submit(const std::string& scene, std::uint64_t hash, const BakeRequestBody& body) const {
  JobRequest job_request;
  job_request.scene = scene;
  job_request.scene_hash = hash;
  job_request.crop = body.crop;
  job_request.settings = body.settings;
  JobStore::Submitted submitted = jobs_.submit(job_request);
  if (!submitted.existing && job_submitted_) job_submitted_();
  return submitted;
}

HttpResponse RestApi::bake_submit(const HttpRequest& request) const {
  BakeRequestBody body = parse_bake_request(json_body(request));
  if (body.steps) return bake_steps(body);
  const auto scene = scenes_.find(body.scene);
  if (!scene) return problem(404, "no scene '" + body.scene + "' on this server (GET /api/v1/scenes lists them)", "scene");
  if (auto bad = crop_problem(*scene, body.crop)) return std::move(*bad);
  const JobStore::Submitted submitted = submit(scene->id, scene->hash, body);
  Json j = job_json(submitted.job, now_ms());
  j["existing"] = submitted.existing;
  HttpResponse r = json_response(submitted.job.state == JobState::done ? 200 : 202, j);
  r.headers.emplace_back("location", std::string(kPrefix) + "/bakes/" + submitted.job.id);
  return r;
}

HttpResponse RestApi::bake_steps(const BakeRequestBody& body) const {
  const auto series = scenes_.series(body.scene);
  if (!series) {
    if (scenes_.find(body.scene)) return problem(400, "scene '" + body.scene + "' is not a series: leave out steps", "steps");
    return problem(404, "no scene '" + body.scene + "' on this server (GET /api/v1/scenes lists them)", "scene");
  }
  const auto [first, last] = *body.steps;
  if (last >= series->size())
    return problem(400, steps_of(series->series()), "steps.last");
  if (last - first + 1 > jobs_.limits().max_queued)
    return problem(400, "at most " + std::to_string(jobs_.limits().max_queued) + " steps at once (the queue's limit)", "steps");
  // Every step is checked before any job is queued, so a bad crop queues nothing. Each step is
  // loaded for its geometry hash (through the step cache, whose memory bound holds here too).
  std::vector<std::pair<std::string, std::uint64_t>> steps;  // scene id, geometry hash
  for (std::size_t k = first; k <= last; ++k) {
    std::shared_ptr<const CatalogScene> step;
    try {
      step = series->get(k);
    } catch (const InputError& e) {
      return problem(400, "step " + std::to_string(k) + " does not load: " + e.what(), "steps");
    }
    if (auto bad = crop_problem(*step, body.crop)) return std::move(*bad);
    steps.emplace_back(step->id, step->hash);
  }
  Json list = Json::array();
  std::size_t existing = 0;
  for (const auto& [id, hash] : steps) {
    const JobStore::Submitted submitted = submit(id, hash, body);
    existing += submitted.existing ? 1 : 0;
    list.push_back(job_json(submitted.job, now_ms()));
  }
  const int status = existing == list.size() ? 200 : 202;  // 200: every step was baked (or queued) before
  const std::string first_url = std::string(kPrefix) + "/bakes/" + list.front()["id"].get<std::string>();
  HttpResponse r = json_response(status, {{"bakes", std::move(list)}, {"existing", existing}});
  r.headers.emplace_back("location", first_url);
  return r;
}

HttpResponse RestApi::bake_get(const std::string& id) const {
  const auto job = jobs_.get(id);
  if (!job) return problem(404, "no bake job '" + id + "'", "id");
  return json_response(200, job_json(*job, now_ms()));
}

HttpResponse RestApi::bake_cancel(const std::string& id) const {
  const JobState after = jobs_.cancel(id);
  const auto job = jobs_.get(id);
  if (!job) return problem(404, "no bake job '" + id + "'", "id");
  return json_response(after == JobState::running ? 202 : 200, job_json(*job, now_ms()));
}

HttpResponse RestApi::bake_result(const std::string& id) const {
  const auto job = jobs_.get(id);
  if (!job) return problem(404, "no bake job '" + id + "'", "id");
  if (job->state != JobState::done)
    return problem(409, "bake job " + id + " is " + to_string(job->state) + ": only a done job has a result");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(job->result_path, ec))
    return problem(404, "the result file of bake job " + id + " is missing", "id");
  HttpResponse r;
  r.content_type = "image/x-exr";
  r.file = job->result_path;
  r.headers.emplace_back("content-disposition", "attachment; filename=\"" + id + ".exr\"");
  return r;
}

}  // namespace vicinity::api
