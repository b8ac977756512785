// StaticFiles: which file under the web directory a request path names, and how to send it.
// The one guard against serving anything outside --web: it refuses "..", "." and empty segments,
// backslashes, NUL and any '%' (libwebsockets has already decoded the URI once, so a '%' left is
// a double-encoded attempt), then resolves symlinks and refuses a target outside the root.
// A ".gz" sibling is chosen when the client accepts gzip (sent with Content-Encoding: gzip and
// the original's MIME type). Pure filesystem logic, no lws; any thread.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace vicinity::net {

struct StaticFile {
  int status = 404;            // 200, 403 (refused) or 404
  std::filesystem::path path;  // the file to send when 200
  std::string mime;
  bool gzip = false;           // path is the .gz sibling
};

// `root` must be canonical (std::filesystem::canonical). `uri_path` starts with '/'.
StaticFile resolve_static(const std::filesystem::path& root, std::string_view uri_path, bool accepts_gzip);

// "text/html; charset=utf-8", "text/javascript", ... by extension; application/octet-stream else.
std::string mime_type(const std::filesystem::path& path);

}  // namespace vicinity::net
