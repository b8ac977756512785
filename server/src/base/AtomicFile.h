// AtomicFile: writes a file so that readers see either the old content or the complete new one,
// never a half-written file: data goes to "PATH.tmp-XXXXXX" in the same directory, is fsync'ed,
// then renamed over PATH on commit(). Destroying an uncommitted AtomicFile removes the temporary.
#pragma once

#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

namespace vicinity {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);  // throws InputError if the directory is unwritable
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, std::size_t bytes);
  void write(std::string_view text) { write(text.data(), text.size()); }
  // Flushes, fsyncs and renames the temporary over the target. Throws InputError on I/O failure.
  void commit();

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::string temp_path_;
  std::FILE* file_ = nullptr;
};

}  // namespace vicinity
