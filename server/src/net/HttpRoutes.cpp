// The HTTP side of Server: the token check, GET /metrics, the REST API under /api/ (requests
// collected here with their bodies, handled by api::RestApi on the REST workers, answered from
// deliver_results()), and static files from --web (StaticFiles.h decides what may be served).
// Every response goes out in writable callbacks: its headers in one, its body in the next (or a
// file, which lws streams). Service thread only.
#include <cstring>
#include <vector>

#include "catalog/StepCache.h"
#include "session/ProcessMetrics.h"
#include "net/Server.h"
#include "session/SessionFrames.h"
#include "net/StaticFiles.h"
#include "net/TokenCheck.h"

namespace vicinity::net {

namespace {
// The live bakes' gauges and counters (LiveBakeService::Stats), after Metrics' own.
std::string live_metrics_text(const LiveBakeService::Stats& s) {
  std::string out;
  const auto metric = [&](const char* name, const char* type, const char* help, std::uint64_t value) {
    out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " " + type + "\n" + name + " " + std::to_string(value) + "\n";
  };
  metric("vicinity_live_bakes", "gauge", "Live AO bakes held (viewed, or kept for reuse).", s.bakes);
  metric("vicinity_live_bakes_built", "gauge", "Of those, with live or converged textures in memory.", s.built);
  metric("vicinity_live_bytes", "gauge", "Bytes the live AO memory limit counts now.", s.charged_bytes);
  metric("vicinity_live_evictions_total", "counter", "Live bakes dropped for the memory limit.", s.evictions);
  metric("vicinity_live_steps_total", "counter", "Batches of particles baked live.", s.steps);
  metric("vicinity_live_estimates_total", "counter", "Particles given a first estimate live.", s.estimates);
  metric("vicinity_live_textures_total", "counter", "Particles given their full texture live.", s.full_textures);
  return out;
}
// The step caches of the series served (catalog/StepCache.h), one labelled sample per series.
std::string step_cache_metrics_text(const std::vector<std::shared_ptr<StepCache>>& series) {
  if (series.empty()) return {};
  std::vector<std::pair<std::string, StepCache::Stats>> stats;
  for (const auto& s : series) stats.emplace_back(s->id(), s->stats());
  std::string out;
  const auto metric = [&](const char* name, const char* type, const char* help, auto value_of) {
    out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " " + type + "\n";
    for (const auto& [id, st] : stats) out += std::string(name) + "{series=\"" + id + "\"} " + std::to_string(value_of(st)) + "\n";
  };
  using S = StepCache::Stats;
  metric("vicinity_step_cache_steps", "gauge", "Steps of the series the step cache keeps loaded.", [](const S& s) { return s.cached; });
  metric("vicinity_step_cache_bytes", "gauge", "Bytes those steps are charged (particles and warmed BVHs).",
         [](const S& s) { return s.cached_bytes; });
  metric("vicinity_step_cache_limit_bytes", "gauge", "The step cache's bound (serve --step-cache).", [](const S& s) { return s.limit; });
  metric("vicinity_step_loads_total", "counter", "Steps parsed.", [](const S& s) { return s.loads; });
  metric("vicinity_step_hits_total", "counter", "Steps asked for that were in memory.", [](const S& s) { return s.hits; });
  metric("vicinity_step_prefetch_hits_total", "counter", "Of those, loaded by a prefetch before anyone asked.",
         [](const S& s) { return s.prefetch_hits; });
  metric("vicinity_step_misses_total", "counter", "Steps asked for that had to be loaded first.", [](const S& s) { return s.misses; });
  metric("vicinity_step_evictions_total", "counter", "Steps the cache let go for its bound.", [](const S& s) { return s.evictions; });
  metric("vicinity_step_failures_total", "counter", "Steps that did not load.", [](const S& s) { return s.failures; });
  return out;
}
}  // namespace

namespace {

// Bodies over the API's limit are still read (and dropped) up to this, so the client reads a 413
// instead of a reset connection; beyond it the connection is closed after the 413.
constexpr std::uint64_t kMaxDrainBytes = 16u << 20;

std::string header(lws* wsi, lws_token_indexes token) {
  const int n = lws_hdr_total_length(wsi, token);
  if (n <= 0 || n > 8192) return {};
  std::string out(static_cast<std::size_t>(n) + 1, '\0');
  if (lws_hdr_copy(wsi, out.data(), n + 1, token) < 0) return {};
  out.resize(static_cast<std::size_t>(n));
  return out;
}

api::Method method_of(lws* wsi) {
  const auto has = [&](lws_token_indexes t) { return lws_hdr_total_length(wsi, t) > 0; };
  if (has(WSI_TOKEN_GET_URI)) return api::Method::get;
  if (has(WSI_TOKEN_POST_URI)) return api::Method::post;
  if (has(WSI_TOKEN_PUT_URI)) return api::Method::put;
  if (has(WSI_TOKEN_PATCH_URI)) return api::Method::patch;
  if (has(WSI_TOKEN_DELETE_URI)) return api::Method::del;
  if (has(WSI_TOKEN_OPTIONS_URI)) return api::Method::options;
  if (has(WSI_TOKEN_HEAD_URI)) return api::Method::head;
  return api::Method::other;
}

// The query string's name=value pairs (lws has already decoded them).
std::map<std::string, std::string> query_of(lws* wsi) {
  std::map<std::string, std::string> query;
  char buf[1024];
  for (int i = 0;; ++i) {
    const int n = lws_hdr_copy_fragment(wsi, buf, sizeof buf, WSI_TOKEN_HTTP_URI_ARGS, i);
    if (n < 0) break;
    const std::string arg(buf, static_cast<std::size_t>(n));
    const std::size_t eq = arg.find('=');
    query[arg.substr(0, eq)] = eq == std::string::npos ? "" : arg.substr(eq + 1);
  }
  return query;
}

bool add_header(lws* wsi, const std::string& name, const std::string& value, unsigned char** p, unsigned char* end) {
  const std::string with_colon = name + ":";
  return lws_add_http_header_by_name(wsi, reinterpret_cast<const unsigned char*>(with_colon.c_str()),
                                     reinterpret_cast<const unsigned char*>(value.data()), static_cast<int>(value.size()), p,
                                     end) == 0;
}

}  // namespace

bool Server::request_authorized(lws* wsi) {
  if (config_.token.empty()) return true;
  char buf[512];
  const char* query = lws_get_urlarg_by_name(wsi, "token=", buf, sizeof buf);
  return token_ok(config_.token, header(wsi, WSI_TOKEN_HTTP_AUTHORIZATION),
                  query ? std::optional<std::string_view>(query) : std::nullopt);
}

void Server::reply(lws* wsi, api::HttpResponse response, bool close_after) {
  replies_[wsi] = HttpReply{std::move(response), false, close_after};
  lws_callback_on_writable(wsi);
}

int Server::on_http_writable(lws* wsi) {
  const auto it = replies_.find(wsi);
  if (it == replies_.end()) return 0;
  HttpReply& r = it->second;
  api::HttpResponse& response = r.response;
  if (!response.file.empty()) {
    // lws writes the status line, its own headers and these, then streams the file.
    unsigned char headers[1024];
    unsigned char *p = headers, *end = headers + sizeof headers;
    for (const auto& [name, value] : response.headers)
      if (!add_header(wsi, name, value, &p, end)) return -1;
    if (!add_header(wsi, "cache-control", "no-store", &p, end)) return -1;
    const std::string file = response.file, type = response.content_type;
    replies_.erase(it);
    const int n = lws_serve_http_file(wsi, file.c_str(), type.c_str(), reinterpret_cast<const char*>(headers),
                                      static_cast<int>(p - headers));
    if (n < 0) return -1;
    return n > 0 && lws_http_transaction_completed(wsi) ? -1 : 0;
  }
  if (!r.headers_sent) {
    std::vector<unsigned char> buf(LWS_PRE + 2048);
    unsigned char *start = buf.data() + LWS_PRE, *p = start, *end = buf.data() + buf.size() - 1;
    if (lws_add_http_common_headers(wsi, response.status, response.content_type.c_str(), response.body.size(), &p, end))
      return -1;
    for (const auto& [name, value] : response.headers)
      if (!add_header(wsi, name, value, &p, end)) return -1;
    if (!add_header(wsi, "cache-control", "no-store", &p, end)) return -1;
    if (lws_finalize_write_http_header(wsi, start, &p, end)) return -1;
    r.headers_sent = true;
    lws_callback_on_writable(wsi);  // the body in the next writable callback
    return 0;
  }
  std::vector<unsigned char> buf(LWS_PRE + response.body.size());
  std::memcpy(buf.data() + LWS_PRE, response.body.data(), response.body.size());
  const bool close_after = r.close_after;
  replies_.erase(it);
  if (lws_write(wsi, buf.data() + LWS_PRE, buf.size() - LWS_PRE, LWS_WRITE_HTTP_FINAL) < 0) return -1;
  return close_after || lws_http_transaction_completed(wsi) ? -1 : 0;
}

std::string Server::metrics_text() {
  std::string out = metrics_.text();
  out += "# HELP vicinity_render_queue_depth Render tasks submitted and not finished (queued or rendering).\n"
         "# TYPE vicinity_render_queue_depth gauge\n"
         "vicinity_render_queue_depth " + std::to_string(scheduler_.depth()) + "\n"
         "# HELP vicinity_render_threads Render worker threads.\n"
         "# TYPE vicinity_render_threads gauge\n"
         "vicinity_render_threads " + std::to_string(scheduler_.threads()) + "\n";
  const session::Clock::time_point now = session::Clock::now();
  std::vector<session::SessionFrameSample> sessions;
  sessions.reserve(connections_.size());
  for (const auto& [wsi, c] : connections_)
    sessions.push_back({c.session->frames_sent(), std::chrono::duration<double>(now - c.session->opened()).count()});
  out += session::session_frames_text(sessions);
  if (live_) out += live_metrics_text(live_->stats());
  out += step_cache_metrics_text(scenes_.series_list());
  out += session::process_metrics_text(session::read_process_sample());
  return out;
}

int Server::on_http(lws* wsi, const char* uri) {
  const std::string path = uri ? uri : "/";
  if (!request_authorized(wsi)) {
    api::HttpResponse r =
        api::problem(HTTP_STATUS_UNAUTHORIZED, "this server needs its token: Authorization: Bearer T, or ?token=T");
    r.headers.emplace_back("www-authenticate", "Bearer");
    reply(wsi, std::move(r));
    return 0;
  }
  if (path == "/api" || path.rfind("/api/", 0) == 0) return begin_rest(wsi, path);
  if (path == "/metrics") {
    api::HttpResponse r;
    r.content_type = "text/plain; version=0.0.4; charset=utf-8";
    r.body = metrics_text();
    reply(wsi, std::move(r));
    return 0;
  }
  if (path == "/ws") {
    reply(wsi, api::problem(HTTP_STATUS_BAD_REQUEST, "/ws needs a WebSocket upgrade"));
    return 0;
  }

  const std::string accept = header(wsi, WSI_TOKEN_HTTP_ACCEPT_ENCODING);
  const StaticFile file = resolve_static(web_root_, path, accept.find("gzip") != std::string::npos);
  if (file.status != 200) {
    reply(wsi, file.status == 403 ? api::problem(HTTP_STATUS_FORBIDDEN, "path refused: " + path)
                                  : api::problem(HTTP_STATUS_NOT_FOUND, "no such file: " + path));
    return 0;
  }
  unsigned char headers[512];
  unsigned char *p = headers, *end = headers + sizeof headers;
  if (file.gzip && !add_header(wsi, "content-encoding", "gzip", &p, end)) return -1;
  if (!add_header(wsi, "vary", "accept-encoding", &p, end)) return -1;
  const int n = lws_serve_http_file(wsi, file.path.c_str(), file.mime.c_str(), reinterpret_cast<const char*>(headers),
                                    static_cast<int>(p - headers));
  if (n < 0) return -1;
  if (n > 0 && lws_http_transaction_completed(wsi)) return -1;
  return 0;
}

int Server::begin_rest(lws* wsi, const std::string& path) {
  RestRequest& r = rest_[wsi];
  r = RestRequest{};
  r.serial = next_rest_serial_++;
  r.request.method = method_of(wsi);
  r.request.path = path;
  r.request.query = query_of(wsi);
  r.request.content_type = header(wsi, WSI_TOKEN_HTTP_CONTENT_TYPE);
  const std::string length = header(wsi, WSI_TOKEN_HTTP_CONTENT_LENGTH);
  const std::uint64_t expected = length.empty() ? 0 : std::strtoull(length.c_str(), nullptr, 10);
  if (expected > kMaxDrainBytes) {
    rest_.erase(wsi);
    // Too large even to drain: answer at once and close the connection after the answer.
    reply(wsi, api::problem(413, "the request body of " + length + " bytes is larger than 65536 bytes", "body"), true);
    return 0;
  }
  // A body arrives in LWS_CALLBACK_HTTP_BODY, then LWS_CALLBACK_HTTP_BODY_COMPLETION dispatches;
  // without one (GET, DELETE, an empty POST) there is nothing to wait for.
  if (expected == 0) dispatch_rest(wsi);
  return 0;
}

int Server::on_http_body(lws* wsi, const void* in, std::size_t len) {
  const auto it = rest_.find(wsi);
  if (it == rest_.end()) return 0;
  RestRequest& r = it->second;
  r.body_bytes += len;
  if (r.body_bytes <= api::RestApi::kMaxBodyBytes) r.request.body.append(static_cast<const char*>(in), len);
  return 0;
}

void Server::dispatch_rest(lws* wsi) {
  const auto it = rest_.find(wsi);
  if (it == rest_.end() || it->second.dispatched) return;
  RestRequest& r = it->second;
  r.dispatched = true;
  if (r.body_bytes > api::RestApi::kMaxBodyBytes) {
    const std::string detail = "the request body of " + std::to_string(r.body_bytes) + " bytes is larger than 65536 bytes";
    rest_.erase(it);
    reply(wsi, api::problem(413, detail, "body"));
    return;
  }
  lws_context* context = context_->get();
  rest_workers_->submit([this, context, wsi, serial = r.serial, request = r.request] {
    api::HttpResponse response = api_.handle(request);
    {
      const std::lock_guard lock(results_mutex_);
      rest_results_.push_back({wsi, serial, std::move(response)});
    }
    lws_cancel_service(context);
  });
}

}  // namespace vicinity::net
