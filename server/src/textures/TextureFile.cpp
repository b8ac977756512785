// TextureFile: the baked-texture OpenEXR file (layout in TextureFile.h): TextureFileWriter, which
// streams rows through a raw spill file into the final image, and the readers, which validate
// every header field before any pixel is used.
//
// Why a spill file: the header carries vicinity.ao_max, the maximum over all rows, and
// Imf::OutputFile writes the header before the first pixel, while the baker knows the maximum only
// after its last row. So append() writes rows uncompressed (per row: res*res native floats, then
// res*res bytes of inside flags) to a temporary next to the target while tracking the maximum, and
// commit() streams that spill, a bounded chunk of rows at a time, into an OutputFile whose header
// is final. The spill lives in the target's directory (not TMPDIR, often a RAM-backed tmpfs) and is
// unlinked as soon as it is created: only the open descriptor keeps it, so it disappears with the
// writer or the process, whatever happens. The bounded memory is the chunk buffers plus OpenEXR's
// own line offset table (8 bytes per 16 rows).
//
// Why not AtomicFile for the image: OutputFile seeks back to fill in the line offset table and
// AtomicFile is append-only, and encoding into memory first (as imageio's Exr.cpp does) would hold
// the whole compressed set. So the image goes to "PATH.tmp-XXXXXX" through a seekable Imf::OStream
// over a FILE*, with the same fsync/rename/cleanup rules as AtomicFile.
#include "textures/TextureFile.h"

#include <ImathBox.h>
#include <ImfChannelList.h>
#include <ImfCompression.h>
#include <ImfFloatAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfIntAttribute.h>
#include <ImfName.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <ImfVecAttribute.h>
#include <ImfVersion.h>
#include <Iex.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string_view>

#include "base/InputError.h"

namespace vicinity {

namespace {

constexpr std::string_view kFormatPrefix = "vicinity-textures ";
constexpr int kFormatVersion = 1;
const std::string kFormatValue = std::string(kFormatPrefix) + std::to_string(kFormatVersion);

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

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

// Creates "PATH.tmp-XXXXXX" next to `path` and opens it for writing (and reading when `mode` says
// so). Throws InputError naming `path`: that is the file the user asked for.
std::pair<FilePtr, std::string> create_temp(const std::string& path, const char* mode) {
  std::string pattern = path + ".tmp-XXXXXX";
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw InputError(path + ": cannot create file: " + errno_text());
  std::string temp = name.data();
  FilePtr file(::fdopen(fd, mode));
  if (!file) {
    const std::string why = errno_text();
    ::close(fd);
    ::unlink(temp.c_str());
    throw InputError(path + ": cannot open file: " + why);
  }
  std::setvbuf(file.get(), nullptr, _IOFBF, 1 << 20);
  return {std::move(file), std::move(temp)};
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

// ---------------------------------------------------------------------------------------------
// Streams over FILE*: seekable (OutputFile seeks back for the offset table, InputFile jumps to
// chunks) and buffered (OpenEXR reads headers a few bytes at a time).

class FileOStream final : public Imf::OStream {
 public:
  FileOStream(const std::string& name, std::FILE* file) : Imf::OStream(name.c_str()), file_(file) {}

  void write(const char c[], int n) override {
    if (n < 0 || std::fwrite(c, 1, static_cast<std::size_t>(n), file_) != static_cast<std::size_t>(n))
      fail("write failed");
    pos_ += static_cast<std::uint64_t>(n);
  }
  std::uint64_t tellp() override { return pos_; }
  void seekp(std::uint64_t pos) override {
    if (pos > std::uint64_t(std::numeric_limits<off_t>::max()) ||
        ::fseeko(file_, static_cast<off_t>(pos), SEEK_SET) != 0)
      fail("seek failed");
    pos_ = pos;
  }
  // ~OutputFile writes the line offset table and swallows any exception doing so, so a failure
  // there is only visible here.
  bool failed() const { return failed_; }
  const std::string& error() const { return error_; }

 private:
  [[noreturn]] void fail(const char* what) {
    failed_ = true;
    error_ = std::string(what) + ": " + errno_text();
    throw Iex::IoExc(error_);
  }

  std::FILE* file_;
  std::uint64_t pos_ = 0;
  bool failed_ = false;
  std::string error_;
};

class FileIStream final : public Imf::IStream {
 public:
  FileIStream(const std::string& name, std::FILE* file) : Imf::IStream(name.c_str()), file_(file) {}

  bool read(char c[], int n) override {
    if (n < 0) throw Iex::InputExc("negative read size");
    const std::size_t got = std::fread(c, 1, static_cast<std::size_t>(n), file_);
    pos_ += got;
    if (got != static_cast<std::size_t>(n)) {
      if (std::ferror(file_)) throw Iex::InputExc("read failed: " + errno_text());
      throw Iex::InputExc("unexpected end of file");
    }
    return true;
  }
  std::uint64_t tellg() override { return pos_; }
  void seekg(std::uint64_t pos) override {
    // A corrupt offset table may point anywhere; the next read then reports the end of file.
    if (pos > std::uint64_t(std::numeric_limits<off_t>::max()) ||
        ::fseeko(file_, static_cast<off_t>(pos), SEEK_SET) != 0)
      throw Iex::InputExc("seek to byte " + std::to_string(pos) + " failed");
    std::clearerr(file_);
    pos_ = pos;
  }
  void clear() override { std::clearerr(file_); }

 private:
  std::FILE* file_;
  std::uint64_t pos_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Reading the header.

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

// Scanlines per chunk of each compression method: the offset table has one entry per chunk.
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

struct ParsedHeader {
  TextureFileInfo info;
  Imath::Box2i window;
};

// Walks the attribute list of the header starting at the file's current position (just after the
// version field) and refuses sizes larger than what is left of the file. OpenEXR allocates an
// attribute's claimed size before reading it, so one corrupt size field would otherwise cost
// gigabytes; after this check its own parse is bounded by the file size.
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
  if (format_value != kFormatValue) {
    if (format_value.starts_with(kFormatPrefix))
      throw InputError(path + ": texture file format '" + format_value +
                       "' is not supported (this build reads '" + kFormatValue + "')");
    throw InputError(path + ": not a Vicinity texture file ('" + kAttrFormat + "' is '" +
                     format_value + "')");
  }

  ParsedHeader parsed;
  TextureFileInfo& info = parsed.info;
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
    const Imf::Channel* channel = header.channels().findChannel(name);
    if (!channel)
      throw InputError(path + ": no '" + name + "' channel (a Vicinity texture file has channels '" +
                       kChannelAo + "' and '" + kChannelInside + "')");
    if (channel->xSampling != 1 || channel->ySampling != 1)
      throw InputError(path + ": channel '" + name + "' is subsampled, which is not supported");
  }
  return parsed;
}

// An open texture file whose header has been validated; pixels are read through an InputFile
// created on demand, so read_texture_info never touches the offset table.
class TextureReader {
 public:
  explicit TextureReader(const std::string& path) : path_(path) {
    file_.reset(std::fopen(path.c_str(), "rb"));
    if (!file_) throw InputError(path + ": cannot open file: " + errno_text());
    struct stat st {};
    if (::fstat(::fileno(file_.get()), &st) != 0)
      throw InputError(path + ": cannot read file: " + errno_text());
    if (S_ISDIR(st.st_mode)) throw InputError(path + ": cannot read file: is a directory");
    std::setvbuf(file_.get(), nullptr, _IOFBF, 1 << 16);
    stream_.emplace(path, file_.get());

    guarded(path, "cannot read texture file", [&] {
      // Magic number and version field first, so that a PNG or a text file is called what it is.
      char start[8];
      const std::size_t got = std::fread(start, 1, sizeof start, file_.get());
      if (std::ferror(file_.get())) throw InputError(path + ": cannot read file: " + errno_text());
      if (got < 4 || !Imf::isImfMagic(start)) throw InputError(path + ": not an OpenEXR file");
      if (got < 8) throw InputError(path + ": OpenEXR file ends inside its version field");
      int version = 0;
      for (int i = 3; i >= 0; --i) version = (version << 8) | static_cast<unsigned char>(start[4 + i]);
      if (Imf::isTiled(version) || Imf::isMultiPart(version) || Imf::isNonImage(version))
        throw InputError(path + ": OpenEXR file is tiled, deep or multi-part; a Vicinity texture "
                                "file is a single scanline image");
      check_attribute_sizes(path, file_.get(), std::uint64_t(st.st_size));
      stream_->seekg(8);
      Imf::Header header;
      header.readFrom(*stream_, version);
      header.sanityCheck(false);
      parsed_ = parse_header(path, header);
      // Each chunk costs at least 8 bytes of offset table and 8 of chunk header: a file too short
      // for that is truncated, and refusing it here spares allocating a table for bogus rows.
      const int lines = lines_per_chunk(header.compression());
      const std::uint64_t chunks = (parsed_.info.particles + std::uint64_t(lines) - 1) / std::uint64_t(lines);
      if (std::uint64_t(st.st_size) < stream_->tellg() + 16 * chunks)
        throw InputError(path + ": file of " + std::to_string(st.st_size) +
                         " bytes is too short for " + std::to_string(parsed_.info.particles) +
                         " rows (truncated?)");
    });
  }

  const TextureFileInfo& info() const { return parsed_.info; }

  // Reads `count` rows from `first` into ao, inside and (when the file has it) light
  // (count * texels each); `scratch` holds the inside channel as floats.
  void read_rows(std::uint64_t first, std::size_t count, float* ao, std::uint8_t* inside, float* light,
                 std::vector<float>& scratch) {
    const std::size_t texels = parsed_.info.texels_per_row();
    scratch.resize(count * texels);
    guarded(path_, "cannot read texture file", [&] {
      if (!input_) {
        stream_->seekg(0);
        std::clearerr(file_.get());
        input_ = std::make_unique<Imf::InputFile>(*stream_);
      }
      const Imath::Box2i& window = parsed_.window;
      const int y0 = window.min.y + static_cast<int>(first);
      const Imath::V2i origin(window.min.x, y0);
      const auto width = static_cast<std::int64_t>(texels);
      const std::size_t row_bytes = texels * sizeof(float);
      Imf::FrameBuffer frame;
      frame.insert(kChannelAo, Imf::Slice::Make(Imf::FLOAT, ao, origin, width, std::int64_t(count),
                                                sizeof(float), row_bytes));
      frame.insert(kChannelInside, Imf::Slice::Make(Imf::FLOAT, scratch.data(), origin, width,
                                                    std::int64_t(count), sizeof(float), row_bytes));
      if (parsed_.info.light)
        frame.insert(kChannelLight, Imf::Slice::Make(Imf::FLOAT, light, origin, width, std::int64_t(count),
                                                     sizeof(float), row_bytes));
      input_->setFrameBuffer(frame);
      input_->readPixels(y0, y0 + static_cast<int>(count) - 1);  // converts HALF and UINT too
    });
    for (std::size_t k = 0; k < count * texels; ++k) {
      if (std::isnan(ao[k]))
        throw InputError(path_ + ": row " + std::to_string(first + k / texels) + " texel " +
                         std::to_string(k % texels) + ": ao is NaN");
      // Written as exactly 0 or 1; other writers' HALF or rounded values are read by threshold.
      inside[k] = scratch[k] >= 0.5f ? 1 : 0;
      if (parsed_.info.light && std::isnan(light[k]))
        throw InputError(path_ + ": row " + std::to_string(first + k / texels) + " texel " +
                         std::to_string(k % texels) + ": light is NaN");
    }
  }

 private:
  std::string path_;
  FilePtr file_;
  std::optional<FileIStream> stream_;
  ParsedHeader parsed_;
  std::unique_ptr<Imf::InputFile> input_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// TextureFileWriter

TextureFileWriter::TextureFileWriter(const std::string& path, TextureFileInfo info)
    : path_(path), info_(std::move(info)) {
  info_.ao_max = 0.f;
  if (info_.light) {
    info_.light->max = 0.f;
    // Stored unit length, so readers need not normalise.
    auto& d = info_.light->direction;
    const double n = std::sqrt(double(d[0]) * d[0] + double(d[1]) * d[1] + double(d[2]) * d[2]);
    if (n > 0 && std::isfinite(n))
      for (float& c : d) c = static_cast<float>(c / n);
  }
  validate_info(path_, info_);
  auto [spill, spill_path] = create_temp(path_, "w+b");
  // Unlinked at once: the descriptor keeps the data, and no crash can leave the spill behind.
  ::unlink(spill_path.c_str());
  spill_ = spill.release();
}

TextureFileWriter::~TextureFileWriter() {
  if (spill_) std::fclose(spill_);
}

void TextureFileWriter::append(std::span<const float> ao, std::span<const std::uint8_t> inside, std::span<const float> light) {
  if (committed_) throw InputError(path_ + ": rows appended after the texture file was committed");
  if (spoiled_) throw InputError(path_ + ": rows appended after an earlier write failed");
  const std::size_t texels = info_.texels_per_row();
  if (ao.size() != inside.size())
    throw InputError(path_ + ": " + std::to_string(ao.size()) + " ao values but " +
                     std::to_string(inside.size()) + " inside flags");
  if (ao.size() % texels != 0)
    throw InputError(path_ + ": " + std::to_string(ao.size()) + " texels are not whole rows of " +
                     std::to_string(texels));
  const std::size_t light_size = info_.light ? ao.size() : 0;
  if (light.size() != light_size)
    throw InputError(path_ + ": " + std::to_string(light.size()) + " light values for " + std::to_string(ao.size()) +
                     " ao values" + (info_.light ? "" : " (the file has no light channel)"));
  const std::uint64_t count = ao.size() / texels;
  if (count > info_.particles - rows_)
    throw InputError(path_ + ": " + std::to_string(rows_ + count) + " rows appended, but the file holds " +
                     std::to_string(info_.particles) + " particles");

  // Validated before anything is written, so a refused chunk leaves the writer as it was.
  bool any_finite = any_finite_;
  float ao_max = info_.ao_max;
  for (std::size_t k = 0; k < ao.size(); ++k) {
    const float value = ao[k];
    if (std::isnan(value))
      throw InputError(path_ + ": row " + std::to_string(rows_ + k / texels) + " texel " +
                       std::to_string(k % texels) + ": ao is NaN");
    if (inside[k] > 1)
      throw InputError(path_ + ": row " + std::to_string(rows_ + k / texels) + " texel " +
                       std::to_string(k % texels) + ": inside flag is " + std::to_string(inside[k]) +
                       ", not 0 or 1");
    if (std::isfinite(value) && (!any_finite || value > ao_max)) {
      ao_max = value;
      any_finite = true;
    }
  }
  bool any_finite_light = any_finite_light_;
  float light_max = info_.light ? info_.light->max : 0.f;
  for (std::size_t k = 0; k < light.size(); ++k) {
    const float value = light[k];
    if (std::isnan(value))
      throw InputError(path_ + ": row " + std::to_string(rows_ + k / texels) + " texel " +
                       std::to_string(k % texels) + ": light is NaN");
    if (std::isfinite(value) && (!any_finite_light || value > light_max)) {
      light_max = value;
      any_finite_light = true;
    }
  }
  for (std::uint64_t r = 0; r < count; ++r) {
    const std::size_t at = static_cast<std::size_t>(r) * texels;
    if (std::fwrite(ao.data() + at, sizeof(float), texels, spill_) != texels ||
        std::fwrite(inside.data() + at, 1, texels, spill_) != texels ||
        (info_.light && std::fwrite(light.data() + at, sizeof(float), texels, spill_) != texels)) {
      spoiled_ = true;
      throw InputError(path_ + ": cannot write temporary file: " + errno_text());
    }
  }
  rows_ += count;
  info_.ao_max = ao_max;
  any_finite_ = any_finite;
  if (info_.light) info_.light->max = light_max;
  any_finite_light_ = any_finite_light;
}

void TextureFileWriter::commit() {
  if (committed_) throw InputError(path_ + ": texture file committed twice");
  if (spoiled_) throw InputError(path_ + ": cannot commit: an earlier write failed");
  if (rows_ != info_.particles)
    throw InputError(path_ + ": cannot commit: " + std::to_string(rows_) + " of " +
                     std::to_string(info_.particles) + " particle rows were appended");
  if (std::fflush(spill_) != 0)
    throw InputError(path_ + ": cannot write temporary file: " + errno_text());

  auto [exr, temp_path] = create_temp(path_, "wb");
  // mkstemp creates 0600; texture files are ordinary user files (as AtomicFile does).
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(::fileno(exr.get()), 0666 & ~mask);
  try {
    guarded(path_, "cannot write texture file", [&] { stream_spill_to_exr(temp_path, exr.get()); });
    const bool ok = std::fflush(exr.get()) == 0 && ::fsync(::fileno(exr.get())) == 0;
    const std::string why = errno_text();
    if (std::fclose(exr.release()) != 0 || !ok)
      throw InputError(path_ + ": cannot write file: " + (ok ? errno_text() : why));
    if (std::rename(temp_path.c_str(), path_.c_str()) != 0)
      throw InputError(path_ + ": cannot write file: " + errno_text());
  } catch (...) {
    exr.reset();
    ::unlink(temp_path.c_str());
    throw;
  }
  committed_ = true;
  std::fclose(spill_);
  spill_ = nullptr;
}

// Streams the spill into an OpenEXR image whose header is now complete.
void TextureFileWriter::stream_spill_to_exr(const std::string& temp_path, std::FILE* exr) {
  const std::size_t texels = info_.texels_per_row();
  const int width = static_cast<int>(texels);
  const int height = static_cast<int>(info_.particles);

  Imf::Header header(width, height);  // data window = display window = (0,0)-(w-1,h-1)
  header.compression() = Imf::ZIP_COMPRESSION;
  header.lineOrder() = Imf::INCREASING_Y;
  // FLOAT, not HALF: ao must come back bit-exact, and other tools read it as is.
  header.channels().insert(kChannelAo, Imf::Channel(Imf::FLOAT));
  header.channels().insert(kChannelInside, Imf::Channel(Imf::FLOAT));
  if (info_.light) {
    header.channels().insert(kChannelLight, Imf::Channel(Imf::FLOAT));
    const auto& d = info_.light->direction;
    header.insert(kAttrLightDirection, Imf::V3fAttribute(Imath::V3f(d[0], d[1], d[2])));
    header.insert(kAttrLightIntensity, Imf::FloatAttribute(info_.light->intensity));
    header.insert(kAttrLightMax, Imf::FloatAttribute(info_.light->max));
  }
  header.insert(kAttrFormat, Imf::StringAttribute(kFormatValue));
  header.insert(kAttrParticles, Imf::StringAttribute(std::to_string(info_.particles)));
  header.insert(kAttrResolution, Imf::IntAttribute(info_.resolution));
  header.insert(kAttrSamples, Imf::IntAttribute(info_.samples));
  header.insert(kAttrSeed, Imf::StringAttribute(std::to_string(info_.seed)));
  header.insert(kAttrGamma, Imf::FloatAttribute(info_.gamma));
  header.insert(kAttrBackground, Imf::StringAttribute(info_.background));
  header.insert(kAttrSceneHash, Imf::StringAttribute(hex16(info_.scene_hash)));
  header.insert(kAttrCrop, Imf::StringAttribute(info_.crop));
  header.insert(kAttrAoMax, Imf::FloatAttribute(info_.ao_max));
  for (const auto& [key, value] : info_.extra)
    header.insert(std::string(kExtraPrefix) + key, Imf::StringAttribute(value));

  const std::size_t chunk = rows_per_chunk(texels);
  const bool with_light = info_.light.has_value();
  const std::size_t record = texels * (sizeof(float) + 1 + (with_light ? sizeof(float) : 0));
  std::vector<unsigned char> raw(chunk * record);
  std::vector<float> ao(chunk * texels), inside(chunk * texels), light(with_light ? chunk * texels : 0);
  if (std::fseek(spill_, 0, SEEK_SET) != 0)
    throw InputError(path_ + ": cannot read temporary file: " + errno_text());

  FileOStream stream(temp_path, exr);
  {
    Imf::OutputFile out(stream, header);
    for (std::uint64_t first = 0; first < info_.particles;) {
      const auto count = static_cast<std::size_t>(std::min<std::uint64_t>(chunk, info_.particles - first));
      if (std::fread(raw.data(), record, count, spill_) != count)
        throw InputError(path_ + ": cannot read temporary file: " +
                         (std::ferror(spill_) ? errno_text() : std::string("it is shorter than written")));
      for (std::size_t r = 0; r < count; ++r) {
        const unsigned char* row = raw.data() + r * record;
        std::memcpy(ao.data() + r * texels, row, texels * sizeof(float));
        const unsigned char* flags = row + texels * sizeof(float);
        for (std::size_t t = 0; t < texels; ++t) inside[r * texels + t] = flags[t] ? 1.f : 0.f;
        if (with_light) std::memcpy(light.data() + r * texels, flags + texels, texels * sizeof(float));
      }
      // Slices are addressed by absolute row, so each chunk's buffers start at row `first`.
      const Imath::V2i origin(0, static_cast<int>(first));
      const std::size_t row_bytes = texels * sizeof(float);
      Imf::FrameBuffer frame;
      frame.insert(kChannelAo, Imf::Slice::Make(Imf::FLOAT, ao.data(), origin, width,
                                                std::int64_t(count), sizeof(float), row_bytes));
      frame.insert(kChannelInside, Imf::Slice::Make(Imf::FLOAT, inside.data(), origin, width,
                                                    std::int64_t(count), sizeof(float), row_bytes));
      if (with_light)
        frame.insert(kChannelLight, Imf::Slice::Make(Imf::FLOAT, light.data(), origin, width,
                                                     std::int64_t(count), sizeof(float), row_bytes));
      out.setFrameBuffer(frame);
      out.writePixels(static_cast<int>(count));
      first += count;
    }
  }  // ~OutputFile writes the line offset table, hiding failures: stream.failed() reports them.
  if (stream.failed()) throw InputError(path_ + ": cannot write file: " + stream.error());
}

// ---------------------------------------------------------------------------------------------
// Readers

TextureFileInfo read_texture_info(const std::string& path) {
  return guarded(path, "cannot read texture file", [&] { return TextureReader(path).info(); });
}

void read_texture_chunks(const std::string& path, std::size_t chunk_rows, const TextureChunkCallback& rows) {
  if (chunk_rows == 0) throw InputError(path + ": texture rows must be read in chunks of at least one row");
  // The callback runs outside `guarded`: its own exceptions are the caller's, not file errors.
  std::unique_ptr<TextureReader> reader =
      guarded(path, "cannot read texture file", [&] { return std::make_unique<TextureReader>(path); });
  const TextureFileInfo& info = reader->info();
  const std::size_t texels = info.texels_per_row();
  const auto chunk = static_cast<std::size_t>(std::min<std::uint64_t>(chunk_rows, info.particles));
  std::vector<float> ao, scratch, light;
  std::vector<std::uint8_t> inside;
  guarded(path, "cannot read texture file", [&] {
    ao.resize(chunk * texels);
    inside.resize(chunk * texels);
    if (info.light) light.resize(chunk * texels);
  });
  for (std::uint64_t first = 0; first < info.particles;) {
    const auto count = static_cast<std::size_t>(std::min<std::uint64_t>(chunk, info.particles - first));
    reader->read_rows(first, count, ao.data(), inside.data(), light.data(), scratch);
    TextureRows chunk_rows_view;
    chunk_rows_view.first_row = first;
    chunk_rows_view.count = count;
    chunk_rows_view.ao = std::span<const float>(ao.data(), count * texels);
    chunk_rows_view.inside = std::span<const std::uint8_t>(inside.data(), count * texels);
    chunk_rows_view.light = std::span<const float>(light.data(), info.light ? count * texels : 0);
    rows(chunk_rows_view);
    first += count;
  }
}

void read_texture_rows(const std::string& path, std::size_t chunk_rows, const TextureRowsCallback& rows) {
  read_texture_chunks(path, chunk_rows, [&](const TextureRows& r) { rows(r.first_row, r.count, r.ao, r.inside); });
}

TextureFileData read_texture_file(const std::string& path) {
  TextureFileData data;
  data.info = read_texture_info(path);
  const std::size_t texels = data.info.texels_per_row();
  // The vectors grow chunk by chunk: a corrupt file that claims many rows fails at its first
  // missing chunk instead of after one huge allocation.
  read_texture_chunks(path, rows_per_chunk(texels), [&](const TextureRows& rows) {
    guarded(path, "cannot read texture file", [&] {
      data.ao.insert(data.ao.end(), rows.ao.begin(), rows.ao.end());
      data.inside.insert(data.inside.end(), rows.inside.begin(), rows.inside.end());
      data.light.insert(data.light.end(), rows.light.begin(), rows.light.end());
    });
  });
  return data;
}

void check_texture_match(const std::string& path, const TextureFileInfo& info,
                         std::uint64_t scene_hash, const std::string& crop, std::uint64_t particles) {
  if (info.scene_hash != scene_hash)
    throw InputError("textures in " + path + " were baked for another scene (hash " +
                     hex16(info.scene_hash) + ", this scene " + hex16(scene_hash) + ")");
  if (info.crop != crop)
    throw InputError("textures in " + path + " were baked for crop '" + info.crop + "', not '" +
                     crop + "'");
  if (info.particles != particles)
    throw InputError("textures in " + path + " hold " + std::to_string(info.particles) +
                     " particles, the crop selects " + std::to_string(particles));
}

}  // namespace vicinity
