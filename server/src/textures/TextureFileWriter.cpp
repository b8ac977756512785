// TextureFileWriter (TextureFile.h): streams rows through a raw spill file into the final image.
//
// Why a spill file: the header carries vicinity.ao_max, the maximum over all rows, and
// Imf::OutputFile writes the header before the first pixel, while the baker knows the maximum only
// after its last row. So append() writes rows uncompressed, as the file will hold them (per row:
// res*res half bit patterns of `ao` with the inside flag as sign bit, then res*res of `light` if
// any: 2 or 4 bytes a texel) to a scratch file next to the target while tracking the maximum,
// and commit() streams that spill, a bounded chunk of rows at a time, into an OutputFile whose
// header is final. The spill lives in the target's directory (not TMPDIR, often a RAM-backed
// tmpfs) and has no name (base/AtomicFile's open_scratch_beside): it disappears with the writer or
// the process, whatever happens. The bounded memory is the chunk buffers plus OpenEXR's own line
// offset table (8 bytes per 16 rows).
//
// The image itself goes through base/AtomicFile, which is seekable: OutputFile seeks back to
// fill in the line offset table. OpenEXR compresses line buffers on its thread pool
// (exr_threads()); the bytes do not depend on the thread count.
#include <ImathBox.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfOutputFile.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "base/AtomicFile.h"
#include "base/Check.h"
#include "base/InputError.h"
#include "textures/TextureFile.h"
#include "textures/TextureFileSchema.h"
#include "textures/TextureFileStreams.h"

namespace vicinity {

using namespace texture_file;

float stored_texture_value(float value) { return half_float(half_bits(value)); }

TextureFileWriter::TextureFileWriter(const std::string& path, TextureFileInfo info, TextureCompression compression)
    : path_(path), info_(std::move(info)), compression_(compression) {
  info_.ao_max = 0.f;
  info_.format_version = kTextureFormatVersion;
  if (info_.light) {
    info_.light->max = 0.f;
    // Stored unit length, so readers need not normalise.
    auto& d = info_.light->direction;
    const double n = std::sqrt(double(d[0]) * d[0] + double(d[1]) * d[1] + double(d[2]) * d[2]);
    if (n > 0 && std::isfinite(n))
      for (float& c : d) c = static_cast<float>(c / n);
  }
  validate_info(path_, info_);
  spill_ = open_scratch_beside(path_);
}

TextureFileWriter::~TextureFileWriter() = default;

void TextureFileWriter::append(std::span<const float> ao, std::span<const std::uint8_t> inside, std::span<const float> light) {
  VICINITY_CHECK(!committed_);  // rows after commit() are the caller's bug, not the user's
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

  // Validated and converted before anything is written, so a refused chunk leaves the writer as it was.
  const auto where = [&](std::size_t k) {
    return path_ + ": row " + std::to_string(rows_ + k / texels) + " texel " + std::to_string(k % texels);
  };
  ao_bits_.resize(ao.size());
  light_bits_.resize(light.size());
  bool any_finite = any_finite_;
  float ao_max = info_.ao_max;
  for (std::size_t k = 0; k < ao.size(); ++k) {
    const float value = ao[k];
    if (std::isnan(value)) throw InputError(where(k) + ": ao is NaN");
    if (value < 0.f)
      throw InputError(where(k) + ": ao is " + std::to_string(value) + ", negative (the file keeps the sign for the inside flag)");
    if (inside[k] > 1) throw InputError(where(k) + ": inside flag is " + std::to_string(inside[k]) + ", not 0 or 1");
    const std::uint16_t bits = half_bits(value);
    // The maximum of what the file holds: readers quantise by it.
    if (half_is_finite(bits) && (!any_finite || half_float(bits) > ao_max)) {
      ao_max = half_float(bits);
      any_finite = true;
    }
    ao_bits_[k] = static_cast<std::uint16_t>(bits | (inside[k] ? kInsideBit : 0u));
  }
  bool any_finite_light = any_finite_light_;
  float light_max = info_.light ? info_.light->max : 0.f;
  for (std::size_t k = 0; k < light.size(); ++k) {
    const float value = light[k];
    if (std::isnan(value)) throw InputError(where(k) + ": light is NaN");
    const std::uint16_t bits = half_bits(value);
    if (half_is_finite(bits) && (!any_finite_light || half_float(bits) > light_max)) {
      light_max = half_float(bits);
      any_finite_light = true;
    }
    light_bits_[k] = bits;
  }
  for (std::uint64_t r = 0; r < count; ++r) {
    const std::size_t at = static_cast<std::size_t>(r) * texels;
    if (std::fwrite(ao_bits_.data() + at, sizeof(std::uint16_t), texels, spill_.get()) != texels ||
        (info_.light && std::fwrite(light_bits_.data() + at, sizeof(std::uint16_t), texels, spill_.get()) != texels)) {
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
  VICINITY_CHECK(!committed_);  // committed twice: the caller's bug
  if (spoiled_) throw InputError(path_ + ": cannot commit: an earlier write failed");
  if (rows_ != info_.particles)
    throw InputError(path_ + ": cannot commit: " + std::to_string(rows_) + " of " +
                     std::to_string(info_.particles) + " particle rows were appended");
  if (std::fflush(spill_.get()) != 0)
    throw InputError(path_ + ": cannot write temporary file: " + errno_text());
  // The image goes to "PATH.tmp-XXXXXX" and is renamed over `path` once complete (AtomicFile).
  AtomicFile exr(path_);
  guarded(path_, "cannot write texture file", [&] { stream_spill_to_exr(exr); });
  exr.commit();
  committed_ = true;
  spill_.reset();
}

// Streams the spill into an OpenEXR image whose header is now complete.
void TextureFileWriter::stream_spill_to_exr(AtomicFile& exr) {
  const std::size_t texels = info_.texels_per_row();
  const int width = static_cast<int>(texels);
  const Imf::Header header = make_header(info_, compression_);
  const std::size_t chunk = rows_per_chunk(texels);
  const bool with_light = info_.light.has_value();
  const std::size_t channels = with_light ? 2 : 1;
  // The spill's records are the rows as the channels lie in the file: one slice per channel,
  // strided over the records, needs no copy.
  std::vector<std::uint16_t> raw(chunk * texels * channels);
  if (std::fseek(spill_.get(), 0, SEEK_SET) != 0)
    throw InputError(path_ + ": cannot read temporary file: " + errno_text());

  AtomicOStream stream(exr);
  {
    Imf::OutputFile out(stream, header, exr_threads());
    for (std::uint64_t first = 0; first < info_.particles;) {
      const auto count = static_cast<std::size_t>(std::min<std::uint64_t>(chunk, info_.particles - first));
      if (std::fread(raw.data(), texels * channels * sizeof(std::uint16_t), count, spill_.get()) != count)
        throw InputError(path_ + ": cannot read temporary file: " +
                         (std::ferror(spill_.get()) ? errno_text() : std::string("it is shorter than written")));
      // Slices are addressed by absolute row, so each chunk's buffers start at row `first`.
      const Imath::V2i origin(0, static_cast<int>(first));
      const std::size_t record_bytes = texels * channels * sizeof(std::uint16_t);
      Imf::FrameBuffer frame;
      frame.insert(kChannelAo, Imf::Slice::Make(Imf::HALF, raw.data(), origin, width, std::int64_t(count),
                                                sizeof(std::uint16_t), record_bytes));
      if (with_light)
        frame.insert(kChannelLight, Imf::Slice::Make(Imf::HALF, raw.data() + texels, origin, width,
                                                     std::int64_t(count), sizeof(std::uint16_t), record_bytes));
      out.setFrameBuffer(frame);
      out.writePixels(static_cast<int>(count));
      first += count;
    }
  }  // ~OutputFile writes the line offset table, hiding failures: stream.failed() reports them.
  if (stream.failed()) throw InputError(path_ + ": cannot write file: " + stream.error());
}

}  // namespace vicinity
