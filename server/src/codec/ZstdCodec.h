// ZstdCodec: the lossless frame formats of the WebSocket stream. An RGB frame is one zstd frame
// of apply_filter's residuals; an edge overlay is one zstd frame of the width*height coverage
// bytes as they are. Every frame records its content size and has no checksum or dictionary
// (docs/CODEC.md is the wire format for the browser's decoder).
//
// The encoder keeps its ZSTD_CCtx, the residual buffer and the output buffer between frames, so
// a steady stream of same-sized frames allocates nothing. Encoders and decoders are not
// thread-safe: one per session or thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "codec/RowFilter.h"

struct ZSTD_CCtx_s;
struct ZSTD_DCtx_s;

namespace vicinity {

class ZstdEncoder {
 public:
  // zstd's compression level (1 is the interactive default; 3 is zstd's own default). Out-of-range
  // levels are clamped by zstd to what it supports.
  explicit ZstdEncoder(int level = 1);
  ~ZstdEncoder();
  ZstdEncoder(ZstdEncoder&&) noexcept;
  ZstdEncoder& operator=(ZstdEncoder&&) noexcept;

  int level() const { return level_; }

  // Lossless RGB frame (rgb.size() == width * height * 3, checked): filter, then one zstd frame.
  // The returned span points into the encoder's buffer, valid until the next call.
  std::span<const std::uint8_t> encode_rgb(std::span<const std::uint8_t> rgb, int width, int height, RowFilter filter);

  // Edge overlay: the per-pixel 0..255 coverage bytes (width * height), compressed as they are.
  std::span<const std::uint8_t> encode_mask(std::span<const std::uint8_t> mask);

 private:
  struct FreeCCtx {
    void operator()(ZSTD_CCtx_s* c) const;
  };
  std::span<const std::uint8_t> compress(std::span<const std::uint8_t> bytes);

  int level_;
  std::unique_ptr<ZSTD_CCtx_s, FreeCCtx> cctx_;
  std::vector<std::uint8_t> residuals_, out_;
};

// For tests, benchmarks and tools. Throws InputError for anything but exactly one complete zstd
// frame that decodes to exactly the expected size. It allocates only buffers of the expected
// size (the frame's declared size is checked first): a payload cannot make it allocate more.
class ZstdDecoder {
 public:
  ZstdDecoder();
  ~ZstdDecoder();
  ZstdDecoder(ZstdDecoder&&) noexcept;
  ZstdDecoder& operator=(ZstdDecoder&&) noexcept;

  // width, height > 0 (else InputError); returns width * height * 3 bytes of RGB.
  std::vector<std::uint8_t> decode_rgb(std::span<const std::uint8_t> bytes, int width, int height, RowFilter filter);
  std::vector<std::uint8_t> decode_mask(std::span<const std::uint8_t> bytes, std::size_t expected_size);

 private:
  struct FreeDCtx {
    void operator()(ZSTD_DCtx_s* d) const;
  };
  void decompress(std::span<const std::uint8_t> bytes, std::span<std::uint8_t> out);

  std::unique_ptr<ZSTD_DCtx_s, FreeDCtx> dctx_;
  std::vector<std::uint8_t> residuals_;
};

}  // namespace vicinity
