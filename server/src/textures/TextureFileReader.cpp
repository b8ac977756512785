// The texture file's readers (TextureFile.h): a TextureReader validates every header field before
// any pixel is used; read_texture_info, read_texture_chunks/rows and read_texture_file are built on it.
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfThreading.h>
#include <ImfVersion.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "base/AtomicFile.h"
#include "base/InputError.h"
#include "textures/TextureFile.h"
#include "textures/TextureFileSchema.h"
#include "textures/TextureFileStreams.h"
#include "textures/ZipChunkReader.h"

namespace vicinity {

using namespace texture_file;

namespace {

class TextureReader {
 public:
  explicit TextureReader(const std::string& path, TextureDecoder decoder = TextureDecoder::kFastest) : path_(path), decoder_(decoder) {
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

  // Buffers for the form a file's version does not deliver directly.
  struct Scratch {
    std::vector<float> ao, inside, light;
    std::vector<std::uint16_t> ao_bits, light_bits;
  };

  // Reads `count` rows from `first` as half bit patterns (ao with the inside flag as sign bit; light
  // when the file has it), count * texels each.
  void read_half_rows(std::uint64_t first, std::size_t count, std::uint16_t* ao_bits, std::uint16_t* light_bits,
                      Scratch& scratch) {
    const std::size_t n = count * parsed_.info.texels_per_row();
    if (parsed_.info.format_version >= 2) {
      if (const ZipChunkReader* chunks = zip_chunks()) {
        std::uint16_t* const planes[] = {ao_bits, light_bits};
        guarded(path_, "cannot read texture file", [&] { chunks->read(first, count, std::span<std::uint16_t* const>(planes, light_bits ? 2 : 1)); });
      } else {
        decode(first, count, Imf::HALF, ao_bits, nullptr, light_bits);
      }
      check_finite_halves(first, std::span<const std::uint16_t>(ao_bits, n), "ao");
      if (light_bits) check_finite_halves(first, std::span<const std::uint16_t>(light_bits, n), "light");
      return;
    }
    guarded(path_, "cannot read texture file", [&] {
      scratch.ao.resize(n);
      scratch.inside.resize(n);
      if (light_bits) scratch.light.resize(n);
    });
    decode(first, count, Imf::FLOAT, scratch.ao.data(), scratch.inside.data(), light_bits ? scratch.light.data() : nullptr);
    for (std::size_t k = 0; k < n; ++k) {
      const float value = scratch.ao[k];
      if (std::isnan(value)) throw_nan(first, k, "ao");
      // Written as exactly 0 or 1; other writers' HALF or rounded values are read by threshold.
      const bool inside = scratch.inside[k] >= 0.5f;
      ao_bits[k] = static_cast<std::uint16_t>(half_bits(std::max(0.f, value)) | (inside ? kInsideBit : 0u));
      if (light_bits) {
        if (std::isnan(scratch.light[k])) throw_nan(first, k, "light");
        light_bits[k] = half_bits(scratch.light[k]);
      }
    }
  }

  // Reads `count` rows from `first` into ao, inside and (when the file has it) light
  // (count * texels each), whatever the file's version.
  void read_rows(std::uint64_t first, std::size_t count, float* ao, std::uint8_t* inside, float* light,
                 Scratch& scratch) {
    const std::size_t n = count * parsed_.info.texels_per_row();
    if (parsed_.info.format_version >= 2) {
      guarded(path_, "cannot read texture file", [&] {
        scratch.ao_bits.resize(n);
        if (light) scratch.light_bits.resize(n);
      });
      read_half_rows(first, count, scratch.ao_bits.data(), light ? scratch.light_bits.data() : nullptr, scratch);
      for (std::size_t k = 0; k < n; ++k) {
        inside[k] = (scratch.ao_bits[k] & kInsideBit) ? 1 : 0;
        ao[k] = half_float(static_cast<std::uint16_t>(scratch.ao_bits[k] & ~kInsideBit));
        if (light) light[k] = half_float(scratch.light_bits[k]);
      }
      return;
    }
    guarded(path_, "cannot read texture file", [&] { scratch.inside.resize(n); });
    decode(first, count, Imf::FLOAT, ao, scratch.inside.data(), light);
    for (std::size_t k = 0; k < n; ++k) {
      if (std::isnan(ao[k])) throw_nan(first, k, "ao");
      // Written as exactly 0 or 1; other writers' HALF or rounded values are read by threshold.
      inside[k] = scratch.inside[k] >= 0.5f ? 1 : 0;
      if (light && std::isnan(light[k])) throw_nan(first, k, "light");
    }
  }

 private:
  // The fast path for the files the writer writes (ZipChunkReader), opened on first use; null when
  // the file is not one (another compression, more channels), which InputFile then reads.
  const ZipChunkReader* zip_chunks() {
    if (!zip_chunks_tried_ && decoder_ == TextureDecoder::kFastest) {
      zip_chunks_tried_ = true;
      std::vector<std::string> channels{kChannelAo};
      if (parsed_.info.light) channels.emplace_back(kChannelLight);
      zip_chunks_ = guarded(path_, "cannot read texture file",
                            [&] { return ZipChunkReader::open(path_, ::fileno(file_.get()), parsed_.info.texels_per_row(), channels); });
    }
    return zip_chunks_.get();
  }

  // NaN is refused by name. The scan has no early exit and no compare, so it vectorises: a NaN's
  // magnitude (above 0x7c00) plus 0x3ff reaches the top bit, no other value's does. Only a file
  // that has one looks for where.
  void check_finite_halves(std::uint64_t first, std::span<const std::uint16_t> bits, const char* channel) const {
    std::uint16_t seen = 0;
    for (const std::uint16_t b : bits) seen |= static_cast<std::uint16_t>((b & 0x7fffu) + 0x3ffu);
    if ((seen & 0x8000u) == 0) return;
    for (std::size_t k = 0; k < bits.size(); ++k)
      if ((bits[k] & 0x7fffu) > 0x7c00u) throw_nan(first, k, channel);
  }

  // Decodes `count` rows from `first` into the given buffers, of `type` (OpenEXR converts from the
  // file's channel types); `inside` is null for a version 2 file, `light` null without light.
  void decode(std::uint64_t first, std::size_t count, Imf::PixelType type, void* ao, void* inside, void* light) {
    guarded(path_, "cannot read texture file", [&] {
      if (!input_) {
        stream_->seekg(0);
        std::clearerr(file_.get());
        input_ = std::make_unique<Imf::InputFile>(*stream_, exr_threads());
      }
      const std::size_t texels = parsed_.info.texels_per_row();
      const Imath::Box2i& window = parsed_.window;
      const int y0 = window.min.y + static_cast<int>(first);
      const Imath::V2i origin(window.min.x, y0);
      const auto width = static_cast<std::int64_t>(texels);
      const std::size_t size = type == Imf::HALF ? sizeof(std::uint16_t) : sizeof(float);
      Imf::FrameBuffer frame;
      const auto add = [&](const char* name, void* data) {
        if (data) frame.insert(name, Imf::Slice::Make(type, data, origin, width, std::int64_t(count), size, size * texels));
      };
      add(kChannelAo, ao);
      add(kChannelInside, inside);
      add(kChannelLight, light);
      input_->setFrameBuffer(frame);
      input_->readPixels(y0, y0 + static_cast<int>(count) - 1);  // converts HALF and UINT too
    });
  }

  [[noreturn]] void throw_nan(std::uint64_t first, std::size_t k, const char* channel) const {
    const std::size_t texels = parsed_.info.texels_per_row();
    throw InputError(path_ + ": row " + std::to_string(first + k / texels) + " texel " + std::to_string(k % texels) +
                     ": " + channel + " is NaN");
  }

  std::string path_;
  TextureDecoder decoder_;
  FilePtr file_;
  std::optional<FileIStream> stream_;
  ParsedHeader parsed_;
  std::unique_ptr<Imf::InputFile> input_;
  std::unique_ptr<ZipChunkReader> zip_chunks_;
  bool zip_chunks_tried_ = false;
};

}  // namespace

TextureFileInfo read_texture_info(const std::string& path) {
  return guarded(path, "cannot read texture file", [&] { return TextureReader(path).info(); });
}

namespace {
// The reader of `path` and its rows per chunk: `chunk_rows`, at most the file's.
struct ChunkedReader {
  std::unique_ptr<TextureReader> reader;
  std::size_t chunk = 0;
};
ChunkedReader open_chunked(const std::string& path, std::size_t chunk_rows, TextureDecoder decoder = TextureDecoder::kFastest) {
  if (chunk_rows == 0) throw InputError(path + ": texture rows must be read in chunks of at least one row");
  ChunkedReader r;
  r.reader = guarded(path, "cannot read texture file", [&] { return std::make_unique<TextureReader>(path, decoder); });
  r.chunk = static_cast<std::size_t>(std::min<std::uint64_t>(chunk_rows, r.reader->info().particles));
  return r;
}
}  // namespace

void read_texture_chunks(const std::string& path, std::size_t chunk_rows, const TextureChunkCallback& rows) {
  // The callback runs outside `guarded`: its own exceptions are the caller's, not file errors.
  const auto [reader, chunk] = open_chunked(path, chunk_rows);
  const TextureFileInfo& info = reader->info();
  const std::size_t texels = info.texels_per_row();
  std::vector<float> ao, light;
  std::vector<std::uint8_t> inside;
  TextureReader::Scratch scratch;
  guarded(path, "cannot read texture file", [&] {
    ao.resize(chunk * texels);
    inside.resize(chunk * texels);
    if (info.light) light.resize(chunk * texels);
  });
  for (std::uint64_t first = 0; first < info.particles;) {
    const auto count = static_cast<std::size_t>(std::min<std::uint64_t>(chunk, info.particles - first));
    reader->read_rows(first, count, ao.data(), inside.data(), info.light ? light.data() : nullptr, scratch);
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

void read_texture_half_chunks(const std::string& path, std::size_t chunk_rows, const TextureHalfChunkCallback& rows,
                              TextureDecoder decoder) {
  const auto [reader, chunk] = open_chunked(path, chunk_rows, decoder);
  const TextureFileInfo& info = reader->info();
  const std::size_t texels = info.texels_per_row();
  std::vector<std::uint16_t> ao, light;
  TextureReader::Scratch scratch;
  guarded(path, "cannot read texture file", [&] {
    ao.resize(chunk * texels);
    if (info.light) light.resize(chunk * texels);
  });
  for (std::uint64_t first = 0; first < info.particles;) {
    const auto count = static_cast<std::size_t>(std::min<std::uint64_t>(chunk, info.particles - first));
    reader->read_half_rows(first, count, ao.data(), info.light ? light.data() : nullptr, scratch);
    TextureHalfRows view;
    view.first_row = first;
    view.count = count;
    view.ao = std::span<const std::uint16_t>(ao.data(), count * texels);
    view.light = std::span<const std::uint16_t>(light.data(), info.light ? count * texels : 0);
    rows(view);  // outside `guarded`: the callback's exceptions are the caller's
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
