#include "scene/SeriesFiles.h"

#include <glob.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "base/InputError.h"
#include "scene/Fields.h"
#include "scene/LoadOptions.h"

namespace vicinity {

namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }

bool hidden(const std::filesystem::path& p) { return p.filename().string().rfind('.', 0) == 0; }

// A directory entry is a step when its name says it is a particle file.
bool has_particle_extension(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  const std::string name = p.filename().string();
  return iequals(ext, "txt") || format_from_name(ext).has_value() || name.rfind("dump.", 0) == 0;
}

std::vector<std::string> glob_files(const std::string& pattern) {
  glob_t matches{};
  const int rc = ::glob(pattern.c_str(), GLOB_NOSORT, nullptr, &matches);
  std::vector<std::string> files;
  if (rc == 0)
    for (std::size_t i = 0; i < matches.gl_pathc; ++i) {
      const std::filesystem::path p(matches.gl_pathv[i]);
      std::error_code ec;
      if (std::filesystem::is_regular_file(p, ec) && !hidden(p)) files.push_back(p.string());
    }
  ::globfree(&matches);
  if (rc != 0 && rc != GLOB_NOMATCH) throw InputError(pattern + ": cannot list the files of the pattern");
  if (files.empty()) throw InputError(pattern + ": no file matches the pattern");
  return files;
}

std::vector<std::string> directory_files(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
    if (entry.is_regular_file() && !hidden(entry.path()) && has_particle_extension(entry.path())) files.push_back(entry.path().string());
  if (ec) throw InputError(dir + ": cannot list the directory: " + ec.message());
  if (files.empty()) throw InputError(dir + ": the directory holds no particle files (.ply, .csv, .lammpstrj, .xyz, ...)");
  return files;
}

}  // namespace

FileStamp stamp_of(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw InputError(path + ": cannot stat: " + std::strerror(errno));
  return {static_cast<std::uint64_t>(st.st_size), static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec,
          static_cast<std::uint64_t>(st.st_ino)};
}

bool is_glob_pattern(const std::string& source) { return source.find_first_of("*?[") != std::string::npos; }

std::vector<std::string> series_files(const std::string& source) {
  std::vector<std::string> files;
  std::error_code ec;
  if (is_glob_pattern(source) && !std::filesystem::exists(source, ec)) files = glob_files(source);
  else if (std::filesystem::is_directory(source, ec)) files = directory_files(source);
  else if (std::filesystem::exists(source, ec)) return {source};
  else throw InputError(source + ": no such file");
  std::sort(files.begin(), files.end(), natural_less);
  return files;
}

bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (is_digit(a[i]) && is_digit(b[j])) {
      std::size_t ie = i, je = j;
      while (ie < a.size() && is_digit(a[ie])) ++ie;
      while (je < b.size() && is_digit(b[je])) ++je;
      // Compare the runs as numbers: without leading zeros, the longer one is larger.
      std::size_t is = i, js = j;
      while (is + 1 < ie && a[is] == '0') ++is;
      while (js + 1 < je && b[js] == '0') ++js;
      if (ie - is != je - js) return ie - is < je - js;
      if (const int c = a.compare(is, ie - is, b, js, je - js); c != 0) return c < 0;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  if (i < a.size() || j < b.size()) return a.size() - i < b.size() - j;
  return a < b;  // equal as numbers ("f01" and "f1"): any fixed order
}

std::optional<std::int64_t> number_in_name(const std::string& path) {
  // The name without its extension, unless the extension is the number ("dump.1000").
  const std::filesystem::path name = std::filesystem::path(path).filename();
  const std::string ext = name.extension().string();
  const bool numeric_ext = ext.size() > 1 && std::all_of(ext.begin() + 1, ext.end(), is_digit);
  const std::string stem = numeric_ext ? name.string() : name.stem().string();
  std::size_t end = stem.size();
  while (end > 0 && !is_digit(stem[end - 1])) --end;
  if (end == 0) return std::nullopt;
  std::size_t begin = end;
  while (begin > 0 && is_digit(stem[begin - 1])) --begin;
  if (end - begin > 18) return std::nullopt;
  std::int64_t value = 0;
  parse_integer(std::string_view(stem).substr(begin, end - begin), value);
  return value;
}

}  // namespace vicinity
