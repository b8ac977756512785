// JpegCodec: TurboJPEG calls. libjpeg's error longjmps stay inside turbojpeg.c, which returns -1;
// every such return becomes an InputError (decoding) or a CHECK failure (encoding our own frame,
// which cannot fail short of running out of memory).
#include "codec/JpegCodec.h"

#include <turbojpeg.h>

#include <cstdio>
#include <string>

#include "base/Check.h"
#include "base/InputError.h"

namespace vicinity {

namespace {

constexpr int kSubsampling = TJSAMP_420;
constexpr std::uint64_t kMaxJpegPixels = std::uint64_t{1} << 28;

std::string tj_message(void* handle) { return tjGetErrorStr2(handle); }

}  // namespace

void JpegEncoder::Destroy::operator()(void* handle) const { tjDestroy(handle); }
void JpegDecoder::Destroy::operator()(void* handle) const { tjDestroy(handle); }

JpegEncoder::JpegEncoder() : handle_(tjInitCompress()) { VICINITY_CHECK(handle_ != nullptr); }
JpegEncoder::~JpegEncoder() = default;
JpegEncoder::JpegEncoder(JpegEncoder&&) noexcept = default;
JpegEncoder& JpegEncoder::operator=(JpegEncoder&&) noexcept = default;

std::span<const std::uint8_t> JpegEncoder::encode(std::span<const std::uint8_t> rgb, int width, int height,
                                                  int quality) {
  if (quality < 1 || quality > 100) throw InputError("jpeg: quality must be 1..100, got " + std::to_string(quality));
  VICINITY_CHECK(width > 0 && height > 0);
  VICINITY_CHECK_EQ(rgb.size(), std::size_t(width) * std::size_t(height) * 3);
  const unsigned long bound = tjBufSize(width, height, kSubsampling);
  VICINITY_CHECK(bound != static_cast<unsigned long>(-1));
  if (out_.size() < bound) out_.resize(bound);
  unsigned char* buffer = out_.data();
  unsigned long size = static_cast<unsigned long>(out_.size());
  // NOREALLOC: the library writes into our worst-case buffer and never frees or replaces it.
  const int rc = tjCompress2(handle_.get(), rgb.data(), width, 0, height, TJPF_RGB, &buffer, &size, kSubsampling,
                             quality, TJFLAG_NOREALLOC);
  if (rc != 0) {
    std::fprintf(stderr, "jpeg: %s\n", tj_message(handle_.get()).c_str());
    VICINITY_CHECK_EQ(rc, 0);
  }
  VICINITY_CHECK(buffer == out_.data());
  return {out_.data(), size};
}

JpegDecoder::JpegDecoder() : handle_(tjInitDecompress()) { VICINITY_CHECK(handle_ != nullptr); }
JpegDecoder::~JpegDecoder() = default;
JpegDecoder::JpegDecoder(JpegDecoder&&) noexcept = default;
JpegDecoder& JpegDecoder::operator=(JpegDecoder&&) noexcept = default;

std::vector<std::uint8_t> JpegDecoder::decode(std::span<const std::uint8_t> bytes, int& width, int& height) {
  int w = 0, h = 0, subsampling = 0, colorspace = 0;
  if (tjDecompressHeader3(handle_.get(), bytes.data(), static_cast<unsigned long>(bytes.size()), &w, &h, &subsampling,
                          &colorspace) != 0)
    throw InputError("jpeg: invalid header: " + tj_message(handle_.get()));
  if (w <= 0 || h <= 0 || std::uint64_t(w) * std::uint64_t(h) > kMaxJpegPixels)
    throw InputError("jpeg: unsupported size " + std::to_string(w) + "x" + std::to_string(h));
  std::vector<std::uint8_t> rgb(std::size_t(w) * std::size_t(h) * 3);
  if (tjDecompress2(handle_.get(), bytes.data(), static_cast<unsigned long>(bytes.size()), rgb.data(), w, 0, h,
                    TJPF_RGB, TJFLAG_STOPONWARNING) != 0)
    throw InputError("jpeg: corrupt data: " + tj_message(handle_.get()));
  width = w;
  height = h;
  return rgb;
}

}  // namespace vicinity
