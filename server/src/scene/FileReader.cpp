#include "scene/FileReader.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/InputError.h"

namespace vicinity {

namespace {
constexpr std::size_t kBufferBytes = 1u << 20;

std::string errno_text() { return std::strerror(errno); }

// read(2) that retries on EINTR; returns bytes read (0 at end of file).
std::size_t read_some(int fd, char* out, std::size_t bytes, std::uint64_t offset, const std::string& path) {
  for (;;) {
    const ssize_t n = ::pread(fd, out, bytes, static_cast<off_t>(offset));
    if (n >= 0) return static_cast<std::size_t>(n);
    if (errno != EINTR) throw InputError(path + ": read failed: " + errno_text());
  }
}
}  // namespace

FileHandle::FileHandle(const std::string& path) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw InputError(path + ": cannot open: " + errno_text());
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || S_ISDIR(st.st_mode)) {
    ::close(fd_);
    throw InputError(path + ": not a regular file");
  }
  size_ = static_cast<std::uint64_t>(st.st_size);
  ::posix_fadvise(fd_, 0, 0, POSIX_FADV_SEQUENTIAL);
}

FileHandle::~FileHandle() {
  if (fd_ >= 0) ::close(fd_);
}

LineReader::LineReader(std::string path, std::uint64_t start_offset, std::size_t max_line_bytes)
    : path_(std::move(path)), file_(path_), max_line_bytes_(max_line_bytes), buffer_(kBufferBytes),
      buffer_file_offset_(start_offset), next_offset_(start_offset) {}

bool LineReader::refill() {
  if (eof_) return false;
  // Keep the unread tail; grow only when one line fills the whole buffer.
  if (begin_ > 0) {
    std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
    buffer_file_offset_ += begin_;
    end_ -= begin_;
    begin_ = 0;
  }
  if (end_ == buffer_.size()) {
    if (buffer_.size() >= max_line_bytes_)
      throw InputError(InputLocation::at_line(path_, line_number_ + 1),
                       "line longer than " + std::to_string(max_line_bytes_) + " bytes (is this a text file?)");
    buffer_.resize(std::min(buffer_.size() * 2, max_line_bytes_));
  }
  const std::size_t n = read_some(file_.fd(), buffer_.data() + end_, buffer_.size() - end_,
                                  buffer_file_offset_ + end_, path_);
  if (n == 0) eof_ = true;
  end_ += n;
  return n > 0;
}

bool LineReader::next(std::string_view& line) {
  std::size_t scanned = begin_;
  for (;;) {
    const char* nl = static_cast<const char*>(std::memchr(buffer_.data() + scanned, '\n', end_ - scanned));
    if (nl) {
      const std::size_t pos = static_cast<std::size_t>(nl - buffer_.data());
      std::size_t len = pos - begin_;
      if (len > 0 && buffer_[begin_ + len - 1] == '\r') --len;
      line = std::string_view(buffer_.data() + begin_, len);
      line_offset_ = buffer_file_offset_ + begin_;
      next_offset_ = buffer_file_offset_ + pos + 1;
      begin_ = pos + 1;
      ++line_number_;
      return true;
    }
    const std::size_t unread_before = end_ - begin_;
    if (!refill()) {
      if (begin_ == end_) return false;
      std::size_t len = end_ - begin_;  // last line without a terminator
      if (buffer_[begin_ + len - 1] == '\r') --len;
      line = std::string_view(buffer_.data() + begin_, len);
      line_offset_ = buffer_file_offset_ + begin_;
      next_offset_ = buffer_file_offset_ + end_;
      begin_ = end_;
      ++line_number_;
      return true;
    }
    scanned = begin_ + unread_before;  // refill moved data to the front; rescan only new bytes
  }
}

std::uint64_t LineReader::skip(std::uint64_t n) {
  // Skipping is how a series' index passes over atom lines (scene/StepScanner.h): count newlines
  // a block at a time (std::count vectorises) while a block holds fewer than are left, then find
  // the last ones with memchr; the bookkeeping of next() is done once per buffer, not per line.
  constexpr std::size_t kBlock = 4096;
  std::uint64_t skipped = 0;
  while (skipped < n) {
    const char* const base = buffer_.data();
    const std::size_t start = begin_;
    std::size_t pos = begin_;
    std::uint64_t counted = 0;
    while (pos + kBlock <= end_) {
      std::uint32_t c = 0;  // a byte compare and add per byte: vectorised
      for (std::size_t i = 0; i < kBlock; ++i) c += static_cast<std::uint32_t>(base[pos + i] == '\n');
      if (skipped + counted + c >= n) break;
      counted += c;
      pos += kBlock;
    }
    while (skipped + counted < n) {
      const char* nl = static_cast<const char*>(std::memchr(base + pos, '\n', end_ - pos));
      if (!nl) break;
      pos = static_cast<std::size_t>(nl - base) + 1;
      ++counted;
    }
    if (counted > 0) {
      // pos may be inside a line (a counted block ends anywhere): the lines skipped end at the
      // last newline before it, and the line they end with begins after the newline before that.
      const char* last_nl = static_cast<const char*>(::memrchr(base + start, '\n', pos - start));
      const std::size_t after = static_cast<std::size_t>(last_nl - base) + 1;
      const char* before = after - 1 > start ? static_cast<const char*>(::memrchr(base + start, '\n', after - 1 - start)) : nullptr;
      line_offset_ = buffer_file_offset_ + (before ? static_cast<std::size_t>(before - base) + 1 : start);
      next_offset_ = buffer_file_offset_ + after;
      begin_ = after;
      line_number_ += counted;
      skipped += counted;
    }
    if (skipped == n) break;
    if (!refill()) {
      if (begin_ < end_) {  // the last line, without a terminator
        line_offset_ = buffer_file_offset_ + begin_;
        next_offset_ = buffer_file_offset_ + end_;
        begin_ = end_;
        ++line_number_;
        ++skipped;
      }
      break;
    }
  }
  return skipped;
}

BinaryReader::BinaryReader(std::string path, std::uint64_t start_offset)
    : path_(std::move(path)), file_(path_), offset_(start_offset) {}

bool BinaryReader::read(void* out, std::size_t bytes) {
  char* dst = static_cast<char*>(out);
  std::size_t done = 0;
  while (done < bytes) {
    const std::size_t n = read_some(file_.fd(), dst + done, bytes - done, offset_ + done, path_);
    if (n == 0) return false;
    done += n;
  }
  offset_ += bytes;
  return true;
}

bool BinaryReader::skip(std::uint64_t bytes) {
  if (offset_ + bytes > file_.size()) return false;
  offset_ += bytes;
  return true;
}

}  // namespace vicinity
