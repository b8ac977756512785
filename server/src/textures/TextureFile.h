// TextureFile: the on-disk format of baked per-particle textures, an OpenEXR 3 scanline file that
// other tools can read, and its streaming writer and readers.
//
// Layout (version "vicinity-textures 1"): one ZIP-compressed scanline image of width res*res and
// height N, one row per particle in particle id order. Texel (i, j) of a particle (i = longitude
// index, j = latitude index, both 0..res-1) is at column j*res + i, which is also its index in the
// spans below. FLOAT channel `ao` holds each texel's linear mean visibility (inside texels hold
// their dilated value), FLOAT channel `inside` is 1.0 for inside texels and 0.0 otherwise. Header
// attributes, all prefixed `vicinity.`: format, particles (decimal string: counts may exceed int32),
// resolution (int), samples (int), seed (decimal string), gamma (float), background, scene_hash
// (16 hex digits), crop, ao_max (float: the largest finite `ao` value of the set) and free-form
// string attributes `vicinity.extra.<key>`.
//
// Optional baked direct light: a FLOAT channel `light` in the same layout as `ao` (linear: the
// mean over the texel's samples of intensity * max(0, n.l) * visible), with the attributes
// `vicinity.light_direction` (v3f, towards the light, world frame, unit), `vicinity.light_intensity`
// (float) and `vicinity.light_max` (float: the largest finite `light` value). A file has either
// the channel and all three attributes or none of them; files without it (older files) load as before.
//
// Every error a user can cause (unwritable directory, a file that is not such a texture file, a
// corrupt file) is a vicinity::InputError whose message names the path.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <array>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "base/AtomicFile.h"

namespace vicinity {

struct TextureFileInfo {
  std::uint64_t particles = 0;  // rows; at most INT32_MAX per file (OpenEXR heights are ints)
  int resolution = 16;          // texels per side: a row holds resolution^2 texels
  int samples = 49;
  std::uint64_t seed = 0;
  float gamma = 2.f;
  std::string background = "uniform 1";
  std::uint64_t scene_hash = 0;
  std::string crop = "all";
  float ao_max = 0.f;  // filled in by the writer from the rows it was given (0 if none is finite)
  // Present when the file has a `light` channel (baked direct light).
  struct Light {
    std::array<float, 3> direction{0.f, 0.f, 1.f};  // towards the light, world frame, unit
    float intensity = 1.f;
    float max = 0.f;  // filled in by the writer, like ao_max
  };
  std::optional<Light> light;
  // Free-form key/value strings (e.g. the baker's options), stored as `vicinity.extra.<key>`.
  // Keys must be unique and non-empty; OpenEXR keeps attributes sorted by name, so a file gives
  // them back sorted by key whatever order they were written in.
  std::vector<std::pair<std::string, std::string>> extra;

  std::size_t texels_per_row() const {
    return static_cast<std::size_t>(resolution) * static_cast<std::size_t>(resolution);
  }
};

// Streams rows to disk while a bake is running, so a million-particle bake never holds all its
// float texels in memory. The file appears under `path` only on commit() (temporary file in the
// same directory, fsync, rename); destroying an uncommitted writer leaves nothing behind and any
// old file at `path` untouched. Not thread-safe: one thread appends.
class TextureFileWriter {
 public:
  // info.particles rows will follow; info.ao_max is ignored (the writer computes it). Throws
  // InputError for an invalid info or when no file can be created next to `path`.
  TextureFileWriter(const std::string& path, TextureFileInfo info);
  ~TextureFileWriter();
  TextureFileWriter(const TextureFileWriter&) = delete;
  TextureFileWriter& operator=(const TextureFileWriter&) = delete;

  // k whole rows: k*res*res values in each span, texel t of row r at [r*res*res + t]. inside
  // values must be 0 or 1, ao values must not be NaN (infinities are stored but do not count
  // towards ao_max). `light` has as many values as `ao` when info.light is set (not NaN, likewise)
  // and is empty otherwise. Throws InputError on a bad chunk, which is then not appended (the
  // writer stays usable), on more rows than info.particles, and on I/O errors (which spoil the writer).
  // Appending after commit() is a programming error (CHECK).
  void append(std::span<const float> ao, std::span<const std::uint8_t> inside, std::span<const float> light = {});
  // Writes the OpenEXR file and renames it over `path`. Throws InputError if fewer rows than
  // info.particles were appended or on I/O errors; `path` is then left as it was. Committing
  // twice is a programming error (CHECK).
  void commit();

  std::uint64_t rows_appended() const { return rows_; }
  // The header as it will be written: ao_max is the maximum of the rows appended so far.
  const TextureFileInfo& info() const { return info_; }
  const std::string& path() const { return path_; }

 private:
  void stream_spill_to_exr(AtomicFile& exr);

  std::string path_;
  TextureFileInfo info_;
  FilePtr spill_;  // raw rows in a scratch file without a name: see TextureFileWriter.cpp
  std::uint64_t rows_ = 0;
  bool any_finite_ = false, any_finite_light_ = false;
  bool spoiled_ = false;
  bool committed_ = false;
};

// Whole-file read (for tests and small sets): every row, laid out as append() takes them.
struct TextureFileData {
  TextureFileInfo info;
  std::vector<float> ao;
  std::vector<std::uint8_t> inside;
  std::vector<float> light;  // empty when the file has no light channel
};
TextureFileData read_texture_file(const std::string& path);

// Header only: validated like the other readers, no pixels are decoded.
TextureFileInfo read_texture_info(const std::string& path);

// Streaming read for large sets: calls rows(first_row, count, ao, inside) for consecutive chunks of
// at most chunk_rows rows (chunk_rows >= 1), in order, spans laid out as append() takes them and
// valid only during the call. A corrupt file may throw after some chunks were delivered.
// Exceptions thrown by `rows` itself pass through unchanged.
using TextureRowsCallback = std::function<void(std::uint64_t first_row, std::size_t count,
                                               std::span<const float> ao,
                                               std::span<const std::uint8_t> inside)>;
void read_texture_rows(const std::string& path, std::size_t chunk_rows, const TextureRowsCallback& rows);

// The same, with the light channel: `light` is laid out like `ao`, and empty when the file has none.
struct TextureRows {
  std::uint64_t first_row = 0;
  std::size_t count = 0;
  std::span<const float> ao;
  std::span<const std::uint8_t> inside;
  std::span<const float> light;
};
using TextureChunkCallback = std::function<void(const TextureRows& rows)>;
void read_texture_chunks(const std::string& path, std::size_t chunk_rows, const TextureChunkCallback& rows);

// Checks a file's header (`info`, read from `path`) against what the caller will use it with and
// throws InputError naming the path and what differs: another scene, another crop or another
// particle count, checked in that order.
void check_texture_match(const std::string& path, const TextureFileInfo& info,
                         std::uint64_t scene_hash, const std::string& crop, std::uint64_t particles);

}  // namespace vicinity
