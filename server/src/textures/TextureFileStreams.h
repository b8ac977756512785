// TextureFileStreams: the byte streams OpenEXR reads and writes texture files through. Both are
// seekable (OutputFile seeks back for the offset table, InputFile jumps to chunks) and buffered
// (OpenEXR reads headers a few bytes at a time). The output goes through base/AtomicFile, so a
// texture file appears under its name only when complete. Internal to the textures module.
#pragma once

#include <ImfIO.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "base/AtomicFile.h"

namespace vicinity::texture_file {

class AtomicOStream final : public Imf::OStream {
 public:
  explicit AtomicOStream(AtomicFile& file) : Imf::OStream(file.path().c_str()), file_(file) {}

  void write(const char c[], int n) override;
  std::uint64_t tellp() override { return file_.position(); }
  void seekp(std::uint64_t pos) override;
  // ~OutputFile writes the line offset table and swallows any exception doing so, so a failure
  // there is only visible here.
  bool failed() const { return failed_; }
  const std::string& error() const { return error_; }

 private:
  [[noreturn]] void fail(const std::string& what);

  AtomicFile& file_;
  bool failed_ = false;
  std::string error_;
};

class FileIStream final : public Imf::IStream {
 public:
  FileIStream(const std::string& name, std::FILE* file) : Imf::IStream(name.c_str()), file_(file) {}

  bool read(char c[], int n) override;
  std::uint64_t tellg() override { return pos_; }
  void seekg(std::uint64_t pos) override;
  void clear() override { std::clearerr(file_); }

 private:
  std::FILE* file_;
  std::uint64_t pos_ = 0;
};

}  // namespace vicinity::texture_file
