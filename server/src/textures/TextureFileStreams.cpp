// TextureFileStreams: see TextureFileStreams.h.
#include "textures/TextureFileStreams.h"

#include <Iex.h>
#include <sys/types.h>

#include <limits>

#include "base/InputError.h"
#include "textures/TextureFileSchema.h"

namespace vicinity::texture_file {

void AtomicOStream::write(const char c[], int n) {
  if (n < 0) fail("negative write size");
  try {
    file_.write(c, static_cast<std::size_t>(n));
  } catch (const InputError& e) {
    fail(e.what());
  }
}

void AtomicOStream::seekp(std::uint64_t pos) {
  try {
    file_.seek(pos);
  } catch (const InputError& e) {
    fail(e.what());
  }
}

// OpenEXR expects its own exception types from a stream; the message is kept for the caller.
void AtomicOStream::fail(const std::string& what) {
  failed_ = true;
  error_ = what;
  throw Iex::IoExc(error_);
}

bool FileIStream::read(char c[], int n) {
  if (n < 0) throw Iex::InputExc("negative read size");
  const std::size_t got = std::fread(c, 1, static_cast<std::size_t>(n), file_);
  pos_ += got;
  if (got != static_cast<std::size_t>(n)) {
    if (std::ferror(file_)) throw Iex::InputExc("read failed: " + errno_text());
    throw Iex::InputExc("unexpected end of file");
  }
  return true;
}

void FileIStream::seekg(std::uint64_t pos) {
  // A corrupt offset table may point anywhere; the next read then reports the end of file.
  if (pos > std::uint64_t(std::numeric_limits<off_t>::max()) || ::fseeko(file_, static_cast<off_t>(pos), SEEK_SET) != 0)
    throw Iex::InputExc("seek to byte " + std::to_string(pos) + " failed");
  std::clearerr(file_);
  pos_ = pos;
}

}  // namespace vicinity::texture_file
