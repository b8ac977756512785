#include "base/FileStamp.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include "base/InputError.h"

namespace vicinity {

std::optional<FileStamp> try_stamp_of(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return FileStamp{static_cast<std::uint64_t>(st.st_size),
                   static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec,
                   static_cast<std::uint64_t>(st.st_ino)};
}

FileStamp stamp_of(const std::string& path) {
  if (const std::optional<FileStamp> stamp = try_stamp_of(path)) return *stamp;
  throw InputError(path + ": cannot stat: " + std::strerror(errno));
}

}  // namespace vicinity
