// TextureFileSchema: the header schema of the texture file (TextureFileSchema.h).
#include "textures/TextureFileSchema.h"

#include <ImfChannelList.h>
#include <ImfThreading.h>
#include <ImfFloatAttribute.h>
#include <ImfIntAttribute.h>
#include <ImfName.h>
#include <ImfStringAttribute.h>
#include <ImfVecAttribute.h>
#include <half.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstring>
#include <set>
#include <thread>

#include "base/Check.h"

namespace vicinity::texture_file {

std::size_t rows_per_chunk(std::size_t texels_per_row) {
  return std::clamp<std::size_t>((std::size_t{1} << 20) / texels_per_row, 1, 4096);
}

std::string errno_text() { return std::strerror(errno); }

std::string hex16(std::uint64_t value) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out(16, '0');
  for (int i = 15; i >= 0; --i, value >>= 4) out[static_cast<std::size_t>(i)] = kDigits[value & 15u];
  return out;
}


// The checks both directions share: what the writer refuses to write, the readers refuse to read.
void validate_info(const std::string& path, const TextureFileInfo& info) {
  if (info.resolution < 1)
    throw InputError(path + ": texture resolution " + std::to_string(info.resolution) +
                     " is not positive");
  if (std::int64_t(info.resolution) * info.resolution > INT_MAX)
    throw InputError(path + ": texture resolution " + std::to_string(info.resolution) +
                     " is too large: a row of resolution^2 texels must fit an OpenEXR image width (at most " +
                     std::to_string(INT_MAX) + ")");
  if (info.particles == 0) throw InputError(path + ": a texture file needs at least one particle");
  // OpenEXR image heights are ints; larger sets must be split across files.
  if (info.particles > std::uint64_t(INT32_MAX))
    throw InputError(path + ": " + std::to_string(info.particles) +
                     " particles do not fit one texture file (OpenEXR allows at most " +
                     std::to_string(INT32_MAX) + " rows)");
  if (info.samples < 1)
    throw InputError(path + ": sample count " + std::to_string(info.samples) + " is not positive");
  if (!std::isfinite(info.gamma) || info.gamma <= 0.f)
    throw InputError(path + ": gamma " + std::to_string(info.gamma) + " is not a positive number");
  if (!std::isfinite(info.ao_max))
    throw InputError(path + ": ao_max " + std::to_string(info.ao_max) + " is not finite");
  if (info.light) {
    const auto& d = info.light->direction;
    if (!std::isfinite(d[0]) || !std::isfinite(d[1]) || !std::isfinite(d[2]) || (d[0] == 0.f && d[1] == 0.f && d[2] == 0.f))
      throw InputError(path + ": light_direction is not a finite, non-zero vector");
    if (!(info.light->intensity >= 0.f) || !std::isfinite(info.light->intensity))
      throw InputError(path + ": light_intensity " + std::to_string(info.light->intensity) + " is not a non-negative number");
    if (!std::isfinite(info.light->max))
      throw InputError(path + ": light_max " + std::to_string(info.light->max) + " is not finite");
  }
  std::set<std::string_view> keys;
  for (const auto& [key, value] : info.extra) {
    if (key.empty()) throw InputError(path + ": an extra header key is empty");
    if (key.find('\0') != std::string::npos)
      throw InputError(path + ": extra header key has a NUL byte");
    // OpenEXR readers cut attribute names to 255 bytes: a longer key would come back renamed.
    if (kExtraPrefix.size() + key.size() > std::size_t{Imf::Name::MAX_LENGTH})
      throw InputError(path + ": extra header key '" + key + "' is longer than " +
                       std::to_string(Imf::Name::MAX_LENGTH - kExtraPrefix.size()) + " bytes");
    if (!keys.insert(key).second)
      throw InputError(path + ": extra header key '" + key + "' appears more than once");
  }
}

namespace {

const Imf::Attribute& required_attribute(const std::string& path, const Imf::Header& header,
                                         const char* name) {
  const auto it = header.find(name);
  if (it == header.end()) throw InputError(path + ": attribute '" + name + "' is missing");
  return it.attribute();
}

template <class Typed>
const Typed& typed_attribute(const std::string& path, const Imf::Header& header, const char* name,
                             const char* expected) {
  const Imf::Attribute& attribute = required_attribute(path, header, name);
  const auto* typed = dynamic_cast<const Typed*>(&attribute);
  if (!typed)
    throw InputError(path + ": attribute '" + name + "' has type " + attribute.typeName() +
                     ", expected " + expected);
  return *typed;
}

const std::string& string_attribute(const std::string& path, const Imf::Header& header,
                                    const char* name) {
  return typed_attribute<Imf::StringAttribute>(path, header, name, "string").value();
}

std::uint64_t parse_decimal(const std::string& path, const char* name, const std::string& text) {
  std::uint64_t value = 0;
  const char* end = text.data() + text.size();
  // from_chars accepts no sign and no spaces; requiring it to consume everything refuses "12x".
  const auto [ptr, ec] = std::from_chars(text.data(), end, value, 10);
  if (text.empty() || ec != std::errc() || ptr != end)
    throw InputError(path + ": attribute '" + name + "' is '" + text +
                     "', not a decimal unsigned 64-bit number");
  return value;
}

std::uint64_t parse_hex16(const std::string& path, const char* name, const std::string& text) {
  std::uint64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value, 16);
  if (text.size() != 16 || ec != std::errc() || ptr != end)
    throw InputError(path + ": attribute '" + name + "' is '" + text + "', not 16 hex digits");
  return value;
}


}  // namespace

int lines_per_chunk(Imf::Compression compression) {
  switch (compression) {
    case Imf::ZIP_COMPRESSION:
    case Imf::PXR24_COMPRESSION:
      return 16;
    case Imf::PIZ_COMPRESSION:
    case Imf::B44_COMPRESSION:
    case Imf::B44A_COMPRESSION:
    case Imf::DWAA_COMPRESSION:
      return 32;
    case Imf::DWAB_COMPRESSION:
      return 256;
    default:
      return 1;
  }
}

void check_attribute_sizes(const std::string& path, std::FILE* file, std::uint64_t file_size) {
  std::uint64_t pos = 8;
  const auto read_name = [&](const char* what) {
    std::string name;
    for (;;) {
      const int c = std::fgetc(file);
      if (c == EOF) throw InputError(path + ": OpenEXR header ends inside an attribute " + what);
      ++pos;
      if (c == 0) return name;
      if (name.size() >= std::size_t{Imf::Name::MAX_LENGTH})
        throw InputError(path + ": OpenEXR header has an attribute " + what + " longer than " +
                         std::to_string(Imf::Name::MAX_LENGTH) + " bytes");
      name.push_back(static_cast<char>(c));
    }
  };
  for (;;) {
    const std::string name = read_name("name");
    if (name.empty()) return;  // the header's terminating NUL
    read_name("type");
    unsigned char size_bytes[4];
    if (std::fread(size_bytes, 1, 4, file) != 4)
      throw InputError(path + ": OpenEXR header ends inside attribute '" + name + "'");
    pos += 4;
    const std::uint32_t size = std::uint32_t(size_bytes[0]) | std::uint32_t(size_bytes[1]) << 8 |
                               std::uint32_t(size_bytes[2]) << 16 | std::uint32_t(size_bytes[3]) << 24;
    if (size > file_size - pos)
      throw InputError(path + ": OpenEXR header attribute '" + name + "' claims " +
                       std::to_string(size) + " bytes, more than the file holds (corrupt or truncated)");
    pos += size;
    if (::fseeko(file, static_cast<off_t>(pos), SEEK_SET) != 0)
      throw InputError(path + ": cannot read file: " + errno_text());
  }
}

// Validates the OpenEXR header of a Vicinity texture file and turns it into a TextureFileInfo.
ParsedHeader parse_header(const std::string& path, const Imf::Header& header) {
  // Our own attribute decides whether this is a texture file at all, before anything else
  // complains about a channel or a size that would be fine in some other EXR.
  const auto format = header.find(kAttrFormat);
  if (format == header.end())
    throw InputError(path + ": not a Vicinity texture file (no '" + kAttrFormat + "' attribute)");
  const auto* format_string = dynamic_cast<const Imf::StringAttribute*>(&format.attribute());
  if (!format_string)
    throw InputError(path + ": not a Vicinity texture file ('" + kAttrFormat + "' has type " +
                     format.attribute().typeName() + ", not string)");
  const std::string& format_value = format_string->value();
  int version = 0;
  for (int v = kOldestReadableVersion; v <= kFormatVersion; ++v)
    if (format_value == format_name(v)) version = v;
  if (version == 0) {
    if (format_value.starts_with(kFormatPrefix))
      throw InputError(path + ": texture file format '" + format_value + "' is not supported (this build reads '" +
                       format_name(kOldestReadableVersion) + "' to '" + format_name(kFormatVersion) + "')");
    throw InputError(path + ": not a Vicinity texture file ('" + kAttrFormat + "' is '" +
                     format_value + "')");
  }

  ParsedHeader parsed;
  TextureFileInfo& info = parsed.info;
  info.format_version = version;
  info.particles = parse_decimal(path, kAttrParticles, string_attribute(path, header, kAttrParticles));
  info.resolution = typed_attribute<Imf::IntAttribute>(path, header, kAttrResolution, "int").value();
  info.samples = typed_attribute<Imf::IntAttribute>(path, header, kAttrSamples, "int").value();
  info.seed = parse_decimal(path, kAttrSeed, string_attribute(path, header, kAttrSeed));
  info.gamma = typed_attribute<Imf::FloatAttribute>(path, header, kAttrGamma, "float").value();
  info.background = string_attribute(path, header, kAttrBackground);
  info.scene_hash = parse_hex16(path, kAttrSceneHash, string_attribute(path, header, kAttrSceneHash));
  info.crop = string_attribute(path, header, kAttrCrop);
  info.ao_max = typed_attribute<Imf::FloatAttribute>(path, header, kAttrAoMax, "float").value();
  // Baked light: the channel and its attributes come together (older files have neither).
  const bool light_channel = header.channels().findChannel(kChannelLight) != nullptr;
  const bool light_attribute = header.find(kAttrLightDirection) != header.end();
  if (light_channel != light_attribute)
    throw InputError(path + ": " + (light_channel ? std::string("a '") + kChannelLight + "' channel without the '" + kAttrLightDirection + "' attribute"
                                                  : std::string("a '") + kAttrLightDirection + "' attribute without the '" + kChannelLight + "' channel"));
  if (light_channel) {
    TextureFileInfo::Light light;
    const Imath::V3f d = typed_attribute<Imf::V3fAttribute>(path, header, kAttrLightDirection, "v3f").value();
    light.direction = {d.x, d.y, d.z};
    light.intensity = typed_attribute<Imf::FloatAttribute>(path, header, kAttrLightIntensity, "float").value();
    light.max = typed_attribute<Imf::FloatAttribute>(path, header, kAttrLightMax, "float").value();
    info.light = light;
  }
  for (auto it = header.begin(); it != header.end(); ++it) {
    const std::string_view name = it.name();
    if (!name.starts_with(kExtraPrefix)) continue;
    const auto* value = dynamic_cast<const Imf::StringAttribute*>(&it.attribute());
    if (!value)
      throw InputError(path + ": attribute '" + std::string(name) + "' has type " +
                       it.attribute().typeName() + ", expected string");
    info.extra.emplace_back(std::string(name.substr(kExtraPrefix.size())), value->value());
  }
  validate_info(path, info);

  parsed.window = header.dataWindow();
  const std::int64_t width = std::int64_t(parsed.window.max.x) - parsed.window.min.x + 1;
  const std::int64_t height = std::int64_t(parsed.window.max.y) - parsed.window.min.y + 1;
  const auto side = static_cast<std::int64_t>(std::llround(std::sqrt(double(std::max<std::int64_t>(width, 0)))));
  if (width <= 0 || side * side != width)
    throw InputError(path + ": image width " + std::to_string(width) +
                     " is not the square of a texture resolution");
  if (side != info.resolution)
    throw InputError(path + ": image width " + std::to_string(width) + " holds resolution " +
                     std::to_string(side) + " textures, but '" + kAttrResolution + "' is " +
                     std::to_string(info.resolution));
  if (height <= 0 || std::uint64_t(height) != info.particles)
    throw InputError(path + ": image has " + std::to_string(height) + " rows, but '" +
                     kAttrParticles + "' is " + std::to_string(info.particles));

  for (const char* name : {kChannelAo, kChannelInside, kChannelLight}) {
    if (name == kChannelLight && !info.light) continue;
    if (name == kChannelInside && version >= 2) continue;  // folded into the sign of `ao`
    const Imf::Channel* channel = header.channels().findChannel(name);
    if (!channel)
      throw InputError(path + ": no '" + name + "' channel (a Vicinity texture file of version " + std::to_string(version) +
                       " has " + (version >= 2 ? std::string("channel '") + kChannelAo + "'"
                                               : std::string("channels '") + kChannelAo + "' and '" + kChannelInside + "'") + ")");
    if (channel->xSampling != 1 || channel->ySampling != 1)
      throw InputError(path + ": channel '" + name + "' is subsampled, which is not supported");
    // Version 2 stores the inside flag as the sign bit of HALF values: another type has no such bit to read.
    if (version >= 2 && channel->type != Imf::HALF)
      throw InputError(path + ": channel '" + name + "' is not HALF (a Vicinity texture file of version 2 stores HALF values)");
  }
  return parsed;
}

std::uint16_t half_bits(float value) { return value == 0.f ? std::uint16_t{0} : half(value).bits(); }

float half_float(std::uint16_t bits) {
  half h;
  h.setBits(bits);
  return static_cast<float>(h);
}

std::string format_name(int version) { return std::string(kFormatPrefix) + std::to_string(version); }

Imf::Compression exr_compression(TextureCompression compression) {
  switch (compression) {
    case TextureCompression::none: return Imf::NO_COMPRESSION;
    case TextureCompression::rle: return Imf::RLE_COMPRESSION;
    case TextureCompression::zips: return Imf::ZIPS_COMPRESSION;
    case TextureCompression::zip: return Imf::ZIP_COMPRESSION;
    case TextureCompression::piz: return Imf::PIZ_COMPRESSION;
    case TextureCompression::b44: return Imf::B44_COMPRESSION;
  }
  VICINITY_CHECK(false);
  return Imf::ZIP_COMPRESSION;
}

int exr_threads() {
  // OpenEXR decodes and encodes line buffers on its one global thread pool, which starts empty
  // (everything on the caller's thread). Sized once, to the machine, by the first texture file
  // opened; no other part of Vicinity uses the pool.
  static const int threads = [] {
    const int n = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (Imf::globalThreadCount() < n) Imf::setGlobalThreadCount(n);
    return Imf::globalThreadCount();
  }();
  return threads;
}

Imf::Header make_header(const TextureFileInfo& info, TextureCompression compression) {
  const int width = static_cast<int>(info.texels_per_row());
  const int height = static_cast<int>(info.particles);
  Imf::Header header(width, height);  // data window = display window = (0,0)-(w-1,h-1)
  header.compression() = exr_compression(compression);
  header.lineOrder() = Imf::INCREASING_Y;
  // HALF: 11 significant bits, 8 times finer than the 8-bit texels rendering uses (docs/BAKING.md).
  header.channels().insert(kChannelAo, Imf::Channel(Imf::HALF));
  if (info.light) {
    header.channels().insert(kChannelLight, Imf::Channel(Imf::HALF));
    const auto& d = info.light->direction;
    header.insert(kAttrLightDirection, Imf::V3fAttribute(Imath::V3f(d[0], d[1], d[2])));
    header.insert(kAttrLightIntensity, Imf::FloatAttribute(info.light->intensity));
    header.insert(kAttrLightMax, Imf::FloatAttribute(info.light->max));
  }
  header.insert(kAttrFormat, Imf::StringAttribute(format_name(kFormatVersion)));
  header.insert(kAttrParticles, Imf::StringAttribute(std::to_string(info.particles)));
  header.insert(kAttrResolution, Imf::IntAttribute(info.resolution));
  header.insert(kAttrSamples, Imf::IntAttribute(info.samples));
  header.insert(kAttrSeed, Imf::StringAttribute(std::to_string(info.seed)));
  header.insert(kAttrGamma, Imf::FloatAttribute(info.gamma));
  header.insert(kAttrBackground, Imf::StringAttribute(info.background));
  header.insert(kAttrSceneHash, Imf::StringAttribute(hex16(info.scene_hash)));
  header.insert(kAttrCrop, Imf::StringAttribute(info.crop));
  header.insert(kAttrAoMax, Imf::FloatAttribute(info.ao_max));
  for (const auto& [key, value] : info.extra)
    header.insert(std::string(kExtraPrefix) + key, Imf::StringAttribute(value));
  return header;
}

}  // namespace vicinity::texture_file
