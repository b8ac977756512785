// The HTTP side of Server: token check, GET /metrics, the /api/v1/ dispatch point (the REST
// issue fills it; 404 problem+json until then) and static files from --web (StaticFiles.h
// decides what may be served). Service thread only.
#include <cstring>

#include "net/Server.h"
#include "net/StaticFiles.h"
#include "net/TokenCheck.h"

namespace vicinity::net {

namespace {

std::string json_escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\', out += c;
    else if (static_cast<unsigned char>(c) < 0x20) out += ' ';
    else out += c;
  }
  return out;
}

std::string header(lws* wsi, lws_token_indexes token) {
  const int n = lws_hdr_total_length(wsi, token);
  if (n <= 0 || n > 8192) return {};
  std::string out(static_cast<std::size_t>(n) + 1, '\0');
  if (lws_hdr_copy(wsi, out.data(), n + 1, token) < 0) return {};
  out.resize(static_cast<std::size_t>(n));
  return out;
}

}  // namespace

bool Server::request_authorized(lws* wsi) {
  if (config_.token.empty()) return true;
  char buf[512];
  const char* query = lws_get_urlarg_by_name(wsi, "token=", buf, sizeof buf);
  return token_ok(config_.token, header(wsi, WSI_TOKEN_HTTP_AUTHORIZATION),
                  query ? std::optional<std::string_view>(query) : std::nullopt);
}

int Server::reply(lws* wsi, unsigned status, const std::string& content_type, std::string body) {
  unsigned char buf[LWS_PRE + 1024];
  unsigned char *start = buf + LWS_PRE, *p = start, *end = buf + sizeof buf - 1;
  if (lws_add_http_common_headers(wsi, status, content_type.c_str(), body.size(), &p, end)) return 1;
  if (status == HTTP_STATUS_UNAUTHORIZED &&
      lws_add_http_header_by_name(wsi, reinterpret_cast<const unsigned char*>("www-authenticate:"),
                                  reinterpret_cast<const unsigned char*>("Bearer"), 6, &p, end))
    return 1;
  if (lws_add_http_header_by_name(wsi, reinterpret_cast<const unsigned char*>("cache-control:"),
                                  reinterpret_cast<const unsigned char*>("no-store"), 8, &p, end))
    return 1;
  if (lws_finalize_write_http_header(wsi, start, &p, end)) return 1;
  replies_[wsi].body = std::move(body);
  lws_callback_on_writable(wsi);  // the body goes in the HTTP_WRITEABLE callback
  return 0;
}

int Server::reply_problem(lws* wsi, unsigned status, const std::string& title, const std::string& detail) {
  return reply(wsi, status, "application/problem+json",
               "{\"type\": \"about:blank\", \"title\": \"" + json_escape(title) +
                   "\", \"status\": " + std::to_string(status) + ", \"detail\": \"" + json_escape(detail) + "\"}\n");
}

int Server::on_http_writable(lws* wsi) {
  const auto it = replies_.find(wsi);
  if (it == replies_.end()) return 0;
  std::vector<unsigned char> buf(LWS_PRE + it->second.body.size());
  std::memcpy(buf.data() + LWS_PRE, it->second.body.data(), it->second.body.size());
  replies_.erase(it);
  if (lws_write(wsi, buf.data() + LWS_PRE, buf.size() - LWS_PRE, LWS_WRITE_HTTP_FINAL) < 0) return -1;
  return lws_http_transaction_completed(wsi) ? -1 : 0;
}

int Server::on_http(lws* wsi, const char* uri) {
  const std::string path = uri ? uri : "/";
  if (!request_authorized(wsi))
    return reply_problem(wsi, HTTP_STATUS_UNAUTHORIZED, "Unauthorized",
                         "this server needs its token: Authorization: Bearer T, or ?token=T");
  if (path == "/metrics") return reply(wsi, HTTP_STATUS_OK, "text/plain; version=0.0.4; charset=utf-8", metrics_.text());
  if (path == "/api" || path.rfind("/api/", 0) == 0) {
    // The REST API of the bake-jobs issue dispatches here (/api/v1/...).
    return reply_problem(wsi, HTTP_STATUS_NOT_FOUND, "Not Found", "no such API endpoint: " + path);
  }
  if (path == "/ws") return reply_problem(wsi, HTTP_STATUS_BAD_REQUEST, "Bad Request", "/ws needs a WebSocket upgrade");

  const std::string accept = header(wsi, WSI_TOKEN_HTTP_ACCEPT_ENCODING);
  const StaticFile file = resolve_static(web_root_, path, accept.find("gzip") != std::string::npos);
  if (file.status == 403) return reply_problem(wsi, HTTP_STATUS_FORBIDDEN, "Forbidden", "path refused: " + path);
  if (file.status != 200) return reply_problem(wsi, HTTP_STATUS_NOT_FOUND, "Not Found", "no such file: " + path);

  unsigned char headers[512];
  unsigned char *p = headers, *end = headers + sizeof headers;
  if (file.gzip) {
    if (lws_add_http_header_by_name(wsi, reinterpret_cast<const unsigned char*>("content-encoding:"),
                                    reinterpret_cast<const unsigned char*>("gzip"), 4, &p, end))
      return -1;
  }
  if (lws_add_http_header_by_name(wsi, reinterpret_cast<const unsigned char*>("vary:"),
                                  reinterpret_cast<const unsigned char*>("accept-encoding"), 15, &p, end))
    return -1;
  const int n = lws_serve_http_file(wsi, file.path.c_str(), file.mime.c_str(), reinterpret_cast<const char*>(headers),
                                    static_cast<int>(p - headers));
  if (n < 0) return -1;
  if (n > 0 && lws_http_transaction_completed(wsi)) return -1;
  return 0;
}

}  // namespace vicinity::net
