// ZipChunkReader: the texture readers' fast path for the files the writer writes, a scanline
// OpenEXR file of HALF channels compressed with ZIP (16 lines a chunk) or ZIPS (1 line). Chunks
// are found and read through OpenEXR's Core API, by positional reads of the caller's open file that
// are safe from many threads at once, inflated by libdeflate and un-predicted here, in parallel over the chunks.
// OpenEXR 3.1's InputFile spends about twice the CPU on the same rows: zlib's inflate, a copy of
// every scanline through its frame-buffer slices, and a thread-pool wake-up per line buffer
// (docs/BENCHMARKS.md, "Texture files: the first load"). Internal to the textures module.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace vicinity::texture_file {

class ZipChunkReader {
 public:
  // Opens `path` for chunk reads when it is a single-part scanline file, ZIP or ZIPS, whose channels
  // are exactly `channels` (in the file's, alphabetical, order), all HALF and not subsampled, and
  // whose data window is `width` wide; otherwise nullptr, and the caller reads it by InputFile.
  // The caller has validated the header (TextureReader): this checks only what its own reads need.
  // `fd` (of `path`, open for reading) must stay open while the reader lives; its file offset is
  // neither used nor moved.
  static std::unique_ptr<ZipChunkReader> open(const std::string& path, int fd, std::size_t width, const std::vector<std::string>& channels);
  ~ZipChunkReader();
  ZipChunkReader(const ZipChunkReader&) = delete;
  ZipChunkReader& operator=(const ZipChunkReader&) = delete;

  // Rows [first, first + count) of the data window into planes[c], count * width half bit
  // patterns each, one plane per channel; the chunks in parallel (TBB, the caller's arena). A
  // corrupt or truncated chunk is an InputError naming the file and its rows.
  void read(std::uint64_t first, std::size_t count, std::span<std::uint16_t* const> planes) const;

  int lines_per_chunk() const { return lines_; }

 private:
  struct Context;  // the Core context and the per-thread inflaters and buffers
  ZipChunkReader(std::string path, std::size_t width, std::size_t channels, int lines, int y0, std::unique_ptr<Context> context);
  void read_chunk(std::uint64_t chunk, std::uint64_t first, std::size_t count, std::span<std::uint16_t* const> planes) const;

  std::string path_;
  std::size_t width_;
  std::size_t channels_;
  int lines_;
  int y0_;
  std::unique_ptr<Context> context_;
};

}  // namespace vicinity::texture_file
