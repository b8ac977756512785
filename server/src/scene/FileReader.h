// Streaming readers for the loaders: a line reader for text formats and a byte reader for binary
// ones. Both read through one fixed buffer (never the whole file, never mmap: mapped pages would
// count against the load's peak memory), track where they are for error messages, and never
// block forever: at end of file they say so.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace vicinity {

// An open file descriptor, closed on destruction.
class FileHandle {
 public:
  explicit FileHandle(const std::string& path);  // throws InputError naming the path
  ~FileHandle();
  FileHandle(const FileHandle&) = delete;
  FileHandle& operator=(const FileHandle&) = delete;
  int fd() const { return fd_; }
  std::uint64_t size() const { return size_; }

 private:
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

class LineReader {
 public:
  // Lines longer than max_line_bytes are an InputError (binary garbage must not grow the buffer).
  explicit LineReader(std::string path, std::uint64_t start_offset = 0, std::size_t max_line_bytes = 64u << 20);

  // The next line without its "\n" or "\r\n"; false at end of file. The view stays valid until
  // the next call.
  bool next(std::string_view& line);
  // Skips up to n lines quickly; returns how many were skipped (fewer only at end of file).
  std::uint64_t skip(std::uint64_t n);

  std::uint64_t line_number() const { return line_number_; }       // of the last line returned
  // For a reader opened at a start_offset: the number of the line before that offset, so the
  // lines it returns are numbered as in the whole file.
  void continue_line_numbers_after(std::uint64_t line) { line_number_ = line; }
  std::uint64_t line_offset() const { return line_offset_; }       // its first byte in the file
  std::uint64_t offset_after_line() const { return next_offset_; }  // first byte after it
  const std::string& path() const { return path_; }
  std::uint64_t file_size() const { return file_.size(); }

 private:
  bool refill();  // false at end of file

  std::string path_;
  FileHandle file_;
  std::size_t max_line_bytes_;
  std::vector<char> buffer_;
  std::size_t begin_ = 0, end_ = 0;  // unread bytes are buffer_[begin_, end_)
  std::uint64_t buffer_file_offset_ = 0;  // file offset of buffer_[0]
  bool eof_ = false;
  std::uint64_t line_number_ = 0, line_offset_ = 0, next_offset_ = 0;
};

class BinaryReader {
 public:
  BinaryReader(std::string path, std::uint64_t start_offset);
  // Reads exactly `bytes` bytes; returns false (having read nothing usable) if the file ends first.
  bool read(void* out, std::size_t bytes);
  bool skip(std::uint64_t bytes);
  std::uint64_t offset() const { return offset_; }
  std::uint64_t file_size() const { return file_.size(); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  FileHandle file_;
  std::uint64_t offset_;
};

}  // namespace vicinity
