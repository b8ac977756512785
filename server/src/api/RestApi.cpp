#include "api/RestApi.h"

#include <cstdio>
#include <set>
#include <string_view>

#include "api/JsonBodies.h"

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
  for (const auto& s : scenes_.list()) list.push_back(scene_json(*s));
  return json_response(200, {{"scenes", std::move(list)}});
}

HttpResponse RestApi::scene_get(const std::string& id) const {
  const auto s = scenes_.find(id);
  if (!s) return problem(404, "no scene '" + id + "' on this server (GET /api/v1/scenes lists them)", "id");
  return json_response(200, scene_json(*s));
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

HttpResponse RestApi::bake_submit(const HttpRequest& request) const {
  BakeRequestBody body = parse_bake_request(json_body(request));
  const auto scene = scenes_.find(body.scene);
  if (!scene) return problem(404, "no scene '" + body.scene + "' on this server (GET /api/v1/scenes lists them)", "scene");
  if (body.crop.attribute && !scene->scene.find_attribute(body.crop.attribute->name))
    return problem(400, "the scene has no attribute '" + body.crop.attribute->name + "'", "crop.attribute.name");
  if (body.crop.attribute && !body.crop.attribute->labels.empty()) {
    const Attribute* a = scene->scene.find_attribute(body.crop.attribute->name);
    if (!a->categorical())
      return problem(400, "attribute '" + a->name + "' is numeric: crop it by min and max", "crop.attribute.labels");
    for (const std::string& label : body.crop.attribute->labels)
      if (a->label_index(label) < 0)
        return problem(400, "attribute '" + a->name + "' has no label '" + label + "'", "crop.attribute.labels");
  }
  if (select(scene->scene, body.crop).size() == 0) return problem(400, "selects no particle of the scene", "crop");
  JobRequest job_request;
  job_request.scene = scene->id;
  job_request.scene_hash = scene->hash;
  job_request.crop = body.crop;
  job_request.settings = body.settings;
  const JobStore::Submitted submitted = jobs_.submit(job_request);
  if (!submitted.existing && job_submitted_) job_submitted_();
  Json j = job_json(submitted.job, now_ms());
  j["existing"] = submitted.existing;
  HttpResponse r = json_response(submitted.job.state == JobState::done ? 200 : 202, j);
  r.headers.emplace_back("location", std::string(kPrefix) + "/bakes/" + submitted.job.id);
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
