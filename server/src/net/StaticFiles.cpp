#include "net/StaticFiles.h"

#include <system_error>

namespace vicinity::net {

namespace {

// Inside root after resolving every symlink, and a regular file.
bool inside(const std::filesystem::path& root, const std::filesystem::path& candidate, std::filesystem::path& resolved) {
  std::error_code ec;
  resolved = std::filesystem::canonical(candidate, ec);
  if (ec) return false;
  const std::string r = root.string(), c = resolved.string();
  if (c.size() <= r.size() || c.compare(0, r.size(), r) != 0 || (r.back() != '/' && c[r.size()] != '/')) return false;
  return std::filesystem::is_regular_file(resolved, ec);
}

}  // namespace

std::string mime_type(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".html" || ext == ".htm") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".wasm") return "application/wasm";
  if (ext == ".json" || ext == ".map") return "application/json";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".txt") return "text/plain; charset=utf-8";
  if (ext == ".ico") return "image/x-icon";
  return "application/octet-stream";
}

StaticFile resolve_static(const std::filesystem::path& root, std::string_view uri_path, bool accepts_gzip) {
  StaticFile out;
  if (uri_path.empty() || uri_path.front() != '/') return out.status = 403, out;
  std::string relative;
  std::size_t start = 1;
  while (start <= uri_path.size()) {
    const std::size_t end = std::min(uri_path.find('/', start), uri_path.size());
    const std::string_view segment = uri_path.substr(start, end - start);
    const bool last = end == uri_path.size();
    if (segment.empty() && !last) return out.status = 403, out;  // "//"
    if (segment == "." || segment == "..") return out.status = 403, out;
    for (const char c : segment)
      if (c == '\\' || c == '%' || c == '\0' || static_cast<unsigned char>(c) < 0x20) return out.status = 403, out;
    if (!segment.empty()) relative += (relative.empty() ? "" : "/") + std::string(segment);
    start = end + 1;
  }
  std::filesystem::path wanted = root / relative;
  std::error_code ec;
  if (relative.empty() || uri_path.back() == '/' || std::filesystem::is_directory(wanted, ec)) wanted /= "index.html";

  std::filesystem::path resolved;
  if (!inside(root, wanted, resolved)) {
    // Refused when it exists but resolves outside the root (a symlink out of it); else missing.
    if (std::filesystem::exists(wanted, ec) || std::filesystem::is_symlink(wanted, ec)) out.status = 403;
    return out;
  }
  out.status = 200;
  out.mime = mime_type(wanted);
  out.path = resolved;
  std::filesystem::path gz_resolved;
  if (accepts_gzip && inside(root, std::filesystem::path(wanted.string() + ".gz"), gz_resolved)) {
    out.path = gz_resolved;
    out.gzip = true;
  }
  return out;
}

}  // namespace vicinity::net
