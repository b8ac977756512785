#include "base/AtomicFile.h"

#include <cerrno>
#include <cstdlib>
#include <limits>
#include <cstring>
#include <sys/stat.h>
#include <unistd.h>
#include <tuple>
#include <utility>
#include <vector>

#include "base/InputError.h"

namespace vicinity {

namespace {
std::string errno_text() { return std::strerror(errno); }

// Creates "TARGET.tmp-XXXXXX" and opens it with `mode`; returns the stream and the name.
std::pair<std::FILE*, std::string> create_temp(const std::filesystem::path& target, const char* mode) {
  std::string pattern = target.string() + ".tmp-XXXXXX";
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw InputError(target.string() + ": cannot create file: " + errno_text());
  std::string temp = name.data();
  std::FILE* file = ::fdopen(fd, mode);
  if (!file) {
    const std::string why = errno_text();
    ::close(fd);
    ::unlink(temp.c_str());
    throw InputError(target.string() + ": cannot open file: " + why);
  }
  std::setvbuf(file, nullptr, _IOFBF, 1 << 20);
  return {file, std::move(temp)};
}
}  // namespace

AtomicFile::AtomicFile(std::filesystem::path path) : path_(std::move(path)) {
  std::tie(file_, temp_path_) = create_temp(path_, "wb");
  // mkstemp creates 0600; written results are ordinary user files.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(::fileno(file_), 0666 & ~mask);
}

FilePtr open_scratch_beside(const std::filesystem::path& target) {
  auto [file, temp] = create_temp(target, "w+b");
  // Unlinked at once: the descriptor keeps the data, and no crash can leave it behind.
  ::unlink(temp.c_str());
  return FilePtr(file);
}

AtomicFile::~AtomicFile() {
  if (file_) {
    std::fclose(file_);
    ::unlink(temp_path_.c_str());
  }
}

void AtomicFile::write(const void* data, std::size_t bytes) {
  if (bytes != 0 && std::fwrite(data, 1, bytes, file_) != bytes)
    throw InputError(path_.string() + ": write failed: " + errno_text());
  position_ += bytes;
}

void AtomicFile::seek(std::uint64_t offset) {
  if (offset > std::uint64_t(std::numeric_limits<off_t>::max()) || ::fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0)
    throw InputError(path_.string() + ": seek failed: " + errno_text());
  position_ = offset;
}

void AtomicFile::commit() {
  const bool ok = std::fflush(file_) == 0 && ::fsync(::fileno(file_)) == 0;
  const int saved_errno = errno;
  std::fclose(file_);
  file_ = nullptr;
  if (!ok || std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    if (!ok) errno = saved_errno;
    const std::string why = errno_text();
    ::unlink(temp_path_.c_str());
    throw InputError(path_.string() + ": cannot write file: " + why);
  }
}

}  // namespace vicinity
