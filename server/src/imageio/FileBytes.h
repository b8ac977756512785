// FileBytes (internal to imageio): reads a whole input file into memory, so both decoders work on a
// buffer and every "cannot open / cannot read" error has the same shape whatever the format.
#pragma once

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "base/InputError.h"

namespace vicinity::imageio_detail {

inline std::vector<std::uint8_t> read_file_bytes(const std::string& path) {
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  const std::unique_ptr<std::FILE, Closer> file(std::fopen(path.c_str(), "rb"));
  if (!file) throw InputError(path + ": cannot open file: " + std::strerror(errno));

  std::vector<std::uint8_t> bytes;
  std::uint8_t chunk[1 << 16];
  for (;;) {
    const std::size_t got = std::fread(chunk, 1, sizeof chunk, file.get());
    bytes.insert(bytes.end(), chunk, chunk + got);
    if (got < sizeof chunk) break;
  }
  // fopen succeeds on a directory on Linux; the read then fails with EISDIR.
  if (std::ferror(file.get())) throw InputError(path + ": cannot read file: " + std::strerror(errno));
  return bytes;
}

}  // namespace vicinity::imageio_detail
