// TextureFileSchema: the header schema of the baked-texture OpenEXR file (layout in TextureFile.h),
// shared by its writer and readers: attribute and channel names, the format version, the checks
// both directions share (what the writer refuses to write, the readers refuse to read), the
// header parse, and the pre-parse bound on attribute sizes. Internal to the textures module.
#pragma once

#include <ImathBox.h>
#include <ImfCompression.h>
#include <ImfHeader.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>
#include <string_view>

#include "base/InputError.h"
#include "textures/TextureFile.h"

namespace vicinity::texture_file {

constexpr std::string_view kFormatPrefix = "vicinity-textures ";
// Version 2: HALF `ao` with the inside flag as its sign bit; version 1 (still read): FLOAT `ao`
// and FLOAT `inside`.
constexpr int kFormatVersion = kTextureFormatVersion;
constexpr int kOldestReadableVersion = 1;
// "vicinity-textures N", the value of vicinity.format.
std::string format_name(int version);
// The half bit that marks an inside texel in a version 2 file.
constexpr std::uint16_t kInsideBit = 0x8000;

constexpr const char* kAttrFormat = "vicinity.format";
constexpr const char* kAttrParticles = "vicinity.particles";
constexpr const char* kAttrResolution = "vicinity.resolution";
constexpr const char* kAttrSamples = "vicinity.samples";
constexpr const char* kAttrSeed = "vicinity.seed";
constexpr const char* kAttrGamma = "vicinity.gamma";
constexpr const char* kAttrBackground = "vicinity.background";
constexpr const char* kAttrSceneHash = "vicinity.scene_hash";
constexpr const char* kAttrCrop = "vicinity.crop";
constexpr const char* kAttrAoMax = "vicinity.ao_max";
constexpr const char* kAttrLightDirection = "vicinity.light_direction";
constexpr const char* kAttrLightIntensity = "vicinity.light_intensity";
constexpr const char* kAttrLightMax = "vicinity.light_max";
constexpr std::string_view kExtraPrefix = "vicinity.extra.";

constexpr const char* kChannelAo = "ao";
constexpr const char* kChannelInside = "inside";
constexpr const char* kChannelLight = "light";

// Rows per chunk when the writer converts the spill and read_texture_file reads: at most 4096
// rows and about 2^20 texels (some 13 MB of buffers), at least one row whatever the resolution.
std::size_t rows_per_chunk(std::size_t texels_per_row);

std::string errno_text();
std::string hex16(std::uint64_t value);

// The checks both directions share: what the writer refuses to write, the readers refuse to read.
void validate_info(const std::string& path, const TextureFileInfo& info);

// Converts every exception but our own into an InputError naming the file: OpenEXR reports
// failures as Iex::BaseExc (a std::exception since 3.0) and allocation failures as bad_alloc.
template <class F>
auto guarded(const std::string& path, const char* doing, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path + ": " + doing + ": " + e.what());
  } catch (...) {
    throw InputError(path + ": " + doing + ": unknown error");
  }
}

// Scanlines per chunk of each compression method: the offset table has one entry per chunk.
int lines_per_chunk(Imf::Compression compression);

struct ParsedHeader {
  TextureFileInfo info;
  Imath::Box2i window;
};

// Walks the attribute list of the header starting at the file's current position (just after the
// version field) and refuses sizes larger than what is left of the file. OpenEXR allocates an
// attribute's claimed size before reading it, so one corrupt size field would otherwise cost
// gigabytes; after this check its own parse is bounded by the file size.
void check_attribute_sizes(const std::string& path, std::FILE* file, std::uint64_t file_size);

// Validates the OpenEXR header of a Vicinity texture file and turns it into a TextureFileInfo.
ParsedHeader parse_header(const std::string& path, const Imf::Header& header);

// The header the writer gives a file of `info` (complete: ao_max and light max included).
Imf::Header make_header(const TextureFileInfo& info, TextureCompression compression);
Imf::Compression exr_compression(TextureCompression compression);

// Half precision (IEEE binary16) as the file stores it: the bit pattern of a value (round to nearest
// even; +-0 both become +0, so a set sign bit is always the inside flag), its value, and whether it is finite.
std::uint16_t half_bits(float value);
float half_float(std::uint16_t bits);
inline bool half_is_finite(std::uint16_t bits) { return (bits & 0x7c00u) != 0x7c00u; }

// The thread count to open OpenEXR files with; sizes OpenEXR's global thread pool on first use.
int exr_threads();

}  // namespace vicinity::texture_file
