// AtomicFile: writes a file so that readers see either the old content or the complete new one,
// never a half-written file: data goes to "PATH.tmp-XXXXXX" in the same directory, is fsync'ed,
// then renamed over PATH on commit(). Destroying an uncommitted AtomicFile removes the temporary.
// It is seekable (seek, position), for formats that fill in a table after the data (OpenEXR's
// line offsets). open_scratch_beside() is its unnamed sibling: a read-write temporary that never
// gets a name at all.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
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
  // Moves the write position (bytes from the start); later writes overwrite or extend.
  void seek(std::uint64_t offset);
  std::uint64_t position() const { return position_; }
  // Flushes, fsyncs and renames the temporary over the target. Throws InputError on I/O failure.
  void commit();

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::string temp_path_;
  std::FILE* file_ = nullptr;
  std::uint64_t position_ = 0;
};

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

// A read-write temporary in the directory of `target` (not TMPDIR, often a RAM-backed tmpfs),
// unlinked as soon as it is created: only the returned handle keeps it, so it disappears with the
// handle or the process, whatever happens. Throws InputError naming `target`.
FilePtr open_scratch_beside(const std::filesystem::path& target);

}  // namespace vicinity
