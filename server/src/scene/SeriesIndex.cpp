#include "scene/SeriesIndex.h"

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "base/AtomicFile.h"
#include "base/InputError.h"
#include "scene/Fields.h"

namespace vicinity {

namespace {

// Lines are "key\tfield\tfield...": tabs, because paths and column lists hold spaces. Free text
// (paths, problems) is the last field and has its tabs and newlines turned into spaces.
std::string clean(std::string_view text) {
  std::string out(text);
  for (char& c : out)
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  return out;
}

template <typename T>
std::string optional_field(const std::optional<T>& v) {
  if (!v) return "-";
  if constexpr (std::is_floating_point_v<T>) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", *v);
    return buf;
  } else {
    return std::to_string(*v);
  }
}

std::vector<std::string_view> split_tabs(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t at = 0;
  for (;;) {
    const std::size_t tab = line.find('\t', at);
    out.push_back(line.substr(at, tab == std::string_view::npos ? std::string_view::npos : tab - at));
    if (tab == std::string_view::npos) return out;
    at = tab + 1;
  }
}

bool parse_u64(std::string_view s, std::uint64_t& out) {
  std::int64_t v = 0;
  if (!parse_integer(s, v) || v < 0) return false;
  out = static_cast<std::uint64_t>(v);
  return true;
}

template <typename T>
bool parse_optional(std::string_view s, std::optional<T>& out) {
  if (s == "-") { out.reset(); return true; }
  if constexpr (std::is_floating_point_v<T>) {
    double v = 0;
    if (!parse_number(s, v)) return false;
    out = v;
  } else if constexpr (std::is_signed_v<T>) {
    std::int64_t v = 0;
    if (!parse_integer(s, v)) return false;
    out = v;
  } else {
    std::uint64_t v = 0;
    if (!parse_u64(s, v)) return false;
    out = v;
  }
  return true;
}

std::uint64_t fnv1a(std::string_view s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::filesystem::path user_cache_dir() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return std::filesystem::path(xdg) / "vicinity";
  if (const char* home = std::getenv("HOME"); home && *home) return std::filesystem::path(home) / ".cache" / "vicinity";
  return {};
}

}  // namespace

std::string serialize_index(const SeriesIndex& index) {
  std::ostringstream out;
  out << "vicinity-series-index\t" << SeriesIndex::kVersion << "\n";
  out << "kind\t" << (index.kind == SeriesIndex::Kind::InFile ? "in-file" : "files") << "\n";
  out << "format\t" << format_name(index.format) << "\n";
  out << "source\t" << clean(index.source) << "\n";
  out << "columns\t" << clean(index.columns) << "\n";
  out << "end\t" << index.end_offset << "\t" << index.end_line << "\n";
  for (const IndexedFile& f : index.files)
    out << "file\t" << f.stamp.size << "\t" << f.stamp.mtime_ns << "\t" << f.stamp.inode << "\t" << clean(f.path) << "\n";
  for (const StepInfo& s : index.steps)
    out << "step\t" << s.file << "\t" << s.offset << "\t" << s.line << "\t" << optional_field(s.count) << "\t"
        << optional_field(s.timestep) << "\t" << optional_field(s.time) << "\n";
  for (const std::string& p : index.problems) out << "problem\t" << clean(p) << "\n";
  if (!index.tail_problem.empty()) out << "tail\t" << clean(index.tail_problem) << "\n";
  out << "end-of-index\n";  // a file cut short (it never is: AtomicFile) is not taken for a complete index
  return out.str();
}

std::optional<SeriesIndex> parse_index(std::string_view text) {
  SeriesIndex index;
  bool complete = false, versioned = false;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t nl = text.find('\n', at);
    const std::string_view line = text.substr(at, nl == std::string_view::npos ? std::string_view::npos : nl - at);
    at = nl == std::string_view::npos ? text.size() : nl + 1;
    const std::vector<std::string_view> f = split_tabs(line);
    const std::string_view key = f[0];
    if (key == "vicinity-series-index") {
      versioned = f.size() == 2 && f[1] == std::to_string(SeriesIndex::kVersion);
      if (!versioned) return std::nullopt;
    } else if (!versioned) {
      return std::nullopt;
    } else if (key == "kind" && f.size() == 2) {
      index.kind = f[1] == "files" ? SeriesIndex::Kind::Files : SeriesIndex::Kind::InFile;
    } else if (key == "format" && f.size() == 2) {
      const auto format = format_from_name(f[1]);
      if (!format) return std::nullopt;
      index.format = *format;
    } else if (key == "source" && f.size() == 2) {
      index.source = std::string(f[1]);
    } else if (key == "columns" && f.size() == 2) {
      index.columns = std::string(f[1]);
    } else if (key == "end" && f.size() == 3) {
      if (!parse_u64(f[1], index.end_offset) || !parse_u64(f[2], index.end_line)) return std::nullopt;
    } else if (key == "file" && f.size() == 5) {
      IndexedFile file;
      std::int64_t mtime = 0;
      if (!parse_u64(f[1], file.stamp.size) || !parse_integer(f[2], mtime) || !parse_u64(f[3], file.stamp.inode)) return std::nullopt;
      file.stamp.mtime_ns = mtime;
      file.path = std::string(f[4]);
      index.files.push_back(std::move(file));
    } else if (key == "step" && f.size() == 7) {
      StepInfo s;
      std::uint64_t file = 0;
      if (!parse_u64(f[1], file) || file >= index.files.size() || !parse_u64(f[2], s.offset) || !parse_u64(f[3], s.line) ||
          !parse_optional(f[4], s.count) || !parse_optional(f[5], s.timestep) || !parse_optional(f[6], s.time))
        return std::nullopt;
      s.file = static_cast<std::size_t>(file);
      index.steps.push_back(s);
    } else if (key == "problem" && f.size() == 2) {
      index.problems.emplace_back(f[1]);
    } else if (key == "tail" && f.size() == 2) {
      index.tail_problem = std::string(f[1]);
    } else if (key == "end-of-index") {
      complete = true;
    } else if (!key.empty()) {
      return std::nullopt;
    }
  }
  if (!complete || index.files.empty() || index.format == Format::Auto) return std::nullopt;
  return index;
}

std::optional<SeriesIndex> read_index_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return parse_index(text.str());
}

void write_index_file(const SeriesIndex& index, const std::filesystem::path& path) {
  std::error_code ignored;
  std::filesystem::create_directories(path.parent_path(), ignored);
  AtomicFile file(path);
  file.write(serialize_index(index));
  file.commit();
}

std::vector<std::filesystem::path> index_locations(const std::string& source, const std::filesystem::path& state_dir) {
  std::filesystem::path p(source);
  std::error_code ec;
  const bool directory = std::filesystem::is_directory(p, ec);
  // A pattern's index is named after the pattern, its wildcards made plain.
  std::string name = directory ? std::string() : p.filename().string();
  for (char& c : name)
    if (c == '*' || c == '?' || c == '[' || c == ']') c = '@';
  const std::string file_name = "." + name + (name.empty() ? "" : ".") + "vicinity-index";
  const std::filesystem::path absolute = std::filesystem::absolute(p, ec);
  char hash[20];
  std::snprintf(hash, sizeof hash, "%016" PRIx64, fnv1a(absolute.string()));
  const std::string cache_name = std::string(hash) + "-" + (name.empty() ? "dir" : name) + ".vicinity-index";

  if (!state_dir.empty()) return {state_dir / "series-index" / cache_name};
  std::vector<std::filesystem::path> out;
  out.push_back((directory ? p : p.parent_path()) / file_name);
  if (const std::filesystem::path cache = user_cache_dir(); !cache.empty()) out.push_back(cache / cache_name);
  return out;
}

}  // namespace vicinity
