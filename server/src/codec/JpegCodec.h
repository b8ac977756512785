// JpegCodec: the lossy frame format for slow links, baseline JPEG through libjpeg-turbo's
// TurboJPEG API: RGB in, YCbCr 4:2:0 in the file (half the chroma a colour-mapped render needs
// least), decodable by any browser's <img>/createImageBitmap. Each object owns its tjhandle;
// the encoder reuses its output buffer (sized for the worst case, never reallocated by the
// library). Not thread-safe: one per session or thread.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace vicinity {

class JpegEncoder {
 public:
  JpegEncoder();
  ~JpegEncoder();
  JpegEncoder(JpegEncoder&&) noexcept;
  JpegEncoder& operator=(JpegEncoder&&) noexcept;

  // rgb.size() == width * height * 3 (checked); quality 1..100 (else InputError: it comes from
  // a client's settings). The returned span points into the encoder's buffer, valid until the
  // next call.
  std::span<const std::uint8_t> encode(std::span<const std::uint8_t> rgb, int width, int height, int quality);

 private:
  struct Destroy {
    void operator()(void* handle) const;
  };
  std::unique_ptr<void, Destroy> handle_;
  std::vector<std::uint8_t> out_;
};

// For tests, benchmarks and tools. Throws InputError for anything that is not a complete JPEG
// (libjpeg's warnings, e.g. a truncated scan, count as errors) or is larger than 16384^2 pixels.
class JpegDecoder {
 public:
  JpegDecoder();
  ~JpegDecoder();
  JpegDecoder(JpegDecoder&&) noexcept;
  JpegDecoder& operator=(JpegDecoder&&) noexcept;

  // Returns width * height * 3 bytes of RGB and sets width and height.
  std::vector<std::uint8_t> decode(std::span<const std::uint8_t> bytes, int& width, int& height);

 private:
  struct Destroy {
    void operator()(void* handle) const;
  };
  std::unique_ptr<void, Destroy> handle_;
};

}  // namespace vicinity
