// TextureFile: the on-disk format of baked per-particle textures, an OpenEXR 3 scanline file that
// other tools can read, and its streaming writer and readers.
//
// Layout (version "vicinity-textures 2", written since issue 14): one scanline image of width
// res*res and height N, one row per particle in particle id order, compressed with
// kDefaultTextureCompression. Texel (i, j) of a particle (i = longitude index, j = latitude index,
// both 0..res-1) is at column j*res + i, which is also its index in the spans below. HALF channel
// `ao` holds each texel's linear mean visibility rounded to half precision, with the sign bit as
// the inside flag: an inside texel stores minus its dilated value (-0 for 0). Header attributes,
// all prefixed `vicinity.`: format, particles (decimal string: counts may exceed int32), resolution
// (int), samples (int), seed (decimal string), gamma (float), background, scene_hash (16 hex
// digits), crop, ao_max (float: the largest finite `ao` magnitude of the set, after rounding to
// half) and free-form string attributes `vicinity.extra.<key>`.
//
// Version 1 (still read, never written): FLOAT channel `ao` (the value as baked, inside texels
// positive) and FLOAT channel `inside` (1.0 for inside texels, 0.0 otherwise), ZIP. Readers give
// both versions back in the same form (float ao >= 0, inside flags 0/1); other versions are refused
// with a message naming the version found and the ones this build reads.
//
// Optional baked direct light: a channel `light` (HALF in version 2, FLOAT in version 1) in the
// same layout as `ao` (linear: the mean over the texel's samples of intensity * max(0, n.l) *
// visible), with the attributes `vicinity.light_direction` (v3f, towards the light, world frame,
// unit), `vicinity.light_intensity` (float) and `vicinity.light_max` (float: the largest finite
// `light` value, after rounding). A file has either the channel and all three attributes or none of
// them; files without it load as before.
//
// Every error a user can cause (unwritable directory, a file that is not such a texture file, a
// corrupt file) is a vicinity::InputError whose message names the path. Misuse of the writer by
// its caller (appending after commit, committing twice) is a CHECK.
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

// The version the writer writes (see above).
inline constexpr int kTextureFormatVersion = 2;

// OpenEXR compressions the writer can use (docs/BENCHMARKS.md measures them on baked sets). All
// but b44 are lossless; b44 is lossy on HALF values, which would also lose inside flags, so it is
// there only to be measured.
enum class TextureCompression { none, rle, zips, zip, piz, b44 };
inline constexpr TextureCompression kDefaultTextureCompression = TextureCompression::zip;

// What a file of the current version gives back for a value written as `value` (>= 0): the value
// rounded to half precision (round to nearest even).
float stored_texture_value(float value);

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
  // Set by the readers: the file's layout version (1 or 2). The writer ignores it and always
  // writes kTextureFormatVersion.
  int format_version = kTextureFormatVersion;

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
  TextureFileWriter(const std::string& path, TextureFileInfo info,
                    TextureCompression compression = kDefaultTextureCompression);
  ~TextureFileWriter();
  TextureFileWriter(const TextureFileWriter&) = delete;
  TextureFileWriter& operator=(const TextureFileWriter&) = delete;

  // k whole rows: k*res*res values in each span, texel t of row r at [r*res*res + t]. inside
  // values must be 0 or 1, ao values must be >= 0 (-0 is taken as 0: the file's sign bit is the
  // inside flag) and not NaN (infinities, and values beyond half's range, are stored as infinity
  // but do not count towards ao_max). `light` has as many values as `ao` when info.light is set (not NaN, likewise)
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
  TextureCompression compression_;
  FilePtr spill_;  // raw rows in a scratch file without a name: see TextureFileWriter.cpp
  std::vector<std::uint16_t> ao_bits_, light_bits_;  // append()'s rows as the file stores them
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

// The fastest read, for loading into a TextureSet: rows as half-precision bit patterns (IEEE
// binary16), `ao` with the inside flag as its sign bit, as a version 2 file stores them (a version 1
// file's floats are rounded to half on the way). Spans as above, valid only during the call.
struct TextureHalfRows {
  std::uint64_t first_row = 0;
  std::size_t count = 0;
  std::span<const std::uint16_t> ao;     // sign bit: inside
  std::span<const std::uint16_t> light;  // empty when the file has no light channel
};
using TextureHalfChunkCallback = std::function<void(const TextureHalfRows& rows)>;
// What decodes a file's pixels. kFastest: for what the writer writes (version 2, ZIP or ZIPS, no
// other channels) the chunk reader, in which OpenEXR's Core API finds and reads each chunk and
// libdeflate inflates it, the chunks in parallel on the caller's TBB arena; OpenEXR's InputFile
// for every other file. kOpenExr: InputFile always, the baseline bench_textures measures the
// chunk reader against and the reference the tests hold it to. Both give the same rows.
enum class TextureDecoder { kFastest, kOpenExr };
void read_texture_half_chunks(const std::string& path, std::size_t chunk_rows, const TextureHalfChunkCallback& rows,
                              TextureDecoder decoder = TextureDecoder::kFastest);

// Checks a file's header (`info`, read from `path`) against what the caller will use it with and
// throws InputError naming the path and what differs: another scene, another crop or another
// particle count, checked in that order.
void check_texture_match(const std::string& path, const TextureFileInfo& info,
                         std::uint64_t scene_hash, const std::string& crop, std::uint64_t particles);

}  // namespace vicinity
