// ZstdCodec: zstd's one-shot API on reused contexts. ZSTD_compress2 knows the source size, so
// every frame records its content size (the browser's decoder sizes its output from it); the
// decoder checks the frame's extent and declared size before decompressing into a buffer of
// exactly the expected size, so a corrupt or hostile payload can neither crash it nor make it
// allocate. zstd never calls back into us: there is nothing to guard against unwinding.
#include "codec/ZstdCodec.h"

#include <zstd.h>

#include <cstdio>
#include <string>

#include "base/Check.h"
#include "base/InputError.h"

namespace vicinity {

namespace {

// Refused before allocating (16384 x 16384, as imageio's kMaxImagePixels).
constexpr std::uint64_t kMaxFramePixels = std::uint64_t{1} << 28;

std::string zstd_message(std::size_t code) { return ZSTD_getErrorName(code); }

}  // namespace

void ZstdEncoder::FreeCCtx::operator()(ZSTD_CCtx_s* c) const { ZSTD_freeCCtx(c); }
void ZstdDecoder::FreeDCtx::operator()(ZSTD_DCtx_s* d) const { ZSTD_freeDCtx(d); }

ZstdEncoder::ZstdEncoder(int level) : level_(level), cctx_(ZSTD_createCCtx()) {
  VICINITY_CHECK(cctx_ != nullptr);
  const std::size_t rc = ZSTD_CCtx_setParameter(cctx_.get(), ZSTD_c_compressionLevel, level);
  VICINITY_CHECK(!ZSTD_isError(rc));
}

ZstdEncoder::~ZstdEncoder() = default;
ZstdEncoder::ZstdEncoder(ZstdEncoder&&) noexcept = default;
ZstdEncoder& ZstdEncoder::operator=(ZstdEncoder&&) noexcept = default;

std::span<const std::uint8_t> ZstdEncoder::compress(std::span<const std::uint8_t> bytes) {
  // The buffer only grows (and keeps its largest size), so a stream of frames allocates and
  // zero-fills it once.
  const std::size_t bound = ZSTD_compressBound(bytes.size());
  if (out_.size() < bound) out_.resize(bound);
  const std::size_t n = ZSTD_compress2(cctx_.get(), out_.data(), out_.size(), bytes.data(), bytes.size());
  if (ZSTD_isError(n)) {  // cannot happen with a bound-sized buffer, short of running out of memory
    std::fprintf(stderr, "zstd: %s\n", ZSTD_getErrorName(n));
    VICINITY_CHECK(!ZSTD_isError(n));
  }
  return {out_.data(), n};
}

std::span<const std::uint8_t> ZstdEncoder::encode_rgb(std::span<const std::uint8_t> rgb, int width, int height,
                                                      RowFilter filter) {
  VICINITY_CHECK(width > 0 && height > 0);
  const std::size_t n = std::size_t(width) * std::size_t(height) * 3;
  VICINITY_CHECK_EQ(rgb.size(), n);
  if (residuals_.size() < n) residuals_.resize(n);
  const std::span<std::uint8_t> residuals(residuals_.data(), n);
  apply_filter(filter, rgb, width, height, residuals);
  return compress(residuals);
}

std::span<const std::uint8_t> ZstdEncoder::encode_mask(std::span<const std::uint8_t> mask) { return compress(mask); }

ZstdDecoder::ZstdDecoder() : dctx_(ZSTD_createDCtx()) { VICINITY_CHECK(dctx_ != nullptr); }
ZstdDecoder::~ZstdDecoder() = default;
ZstdDecoder::ZstdDecoder(ZstdDecoder&&) noexcept = default;
ZstdDecoder& ZstdDecoder::operator=(ZstdDecoder&&) noexcept = default;

void ZstdDecoder::decompress(std::span<const std::uint8_t> bytes, std::span<std::uint8_t> out) {
  const std::size_t extent = ZSTD_findFrameCompressedSize(bytes.data(), bytes.size());
  if (ZSTD_isError(extent))
    throw InputError("frame: not one complete zstd frame (" + std::to_string(bytes.size()) +
                     " bytes): " + zstd_message(extent));
  if (extent != bytes.size())
    throw InputError("frame: " + std::to_string(bytes.size() - extent) + " bytes after the zstd frame");
  const unsigned long long declared = ZSTD_getFrameContentSize(bytes.data(), bytes.size());
  if (declared == ZSTD_CONTENTSIZE_ERROR) throw InputError("frame: invalid zstd frame header");
  if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != out.size())
    throw InputError("frame: zstd frame holds " + std::to_string(declared) + " bytes, expected " +
                     std::to_string(out.size()));
  const std::size_t got = ZSTD_decompressDCtx(dctx_.get(), out.data(), out.size(), bytes.data(), bytes.size());
  if (ZSTD_isError(got)) throw InputError("frame: corrupt zstd frame: " + zstd_message(got));
  if (got != out.size())
    throw InputError("frame: zstd frame holds " + std::to_string(got) + " bytes, expected " +
                     std::to_string(out.size()));
}

std::vector<std::uint8_t> ZstdDecoder::decode_rgb(std::span<const std::uint8_t> bytes, int width, int height,
                                                  RowFilter filter) {
  if (width <= 0 || height <= 0 || std::uint64_t(width) * std::uint64_t(height) > kMaxFramePixels)
    throw InputError("frame: unsupported size " + std::to_string(width) + "x" + std::to_string(height));
  if (!row_filter_from_wire(static_cast<std::uint32_t>(filter)))
    throw InputError("frame: unknown row filter " + std::to_string(static_cast<unsigned>(filter)));
  const std::size_t n = std::size_t(width) * std::size_t(height) * 3;
  if (residuals_.size() < n) residuals_.resize(n);
  const std::span<std::uint8_t> residuals(residuals_.data(), n);
  decompress(bytes, residuals);
  std::vector<std::uint8_t> rgb(n);
  undo_filter(filter, residuals, width, height, rgb);
  return rgb;
}

std::vector<std::uint8_t> ZstdDecoder::decode_mask(std::span<const std::uint8_t> bytes, std::size_t expected_size) {
  if (expected_size == 0 || expected_size > kMaxFramePixels)
    throw InputError("frame: unsupported mask size " + std::to_string(expected_size));
  std::vector<std::uint8_t> mask(expected_size);
  decompress(bytes, mask);
  return mask;
}

}  // namespace vicinity
