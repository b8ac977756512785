// ZstdCodec tests: round trips for every filter and level, the payload being exactly a zstd frame
// of apply_filter's residuals (what the browser decodes), the mask format, and every kind of bad
// payload (empty, garbage, truncated, flipped, too large, too small, trailing, skippable, no size).
#include "codec/ZstdCodec.h"

#include <gtest/gtest.h>

#include <zstd.h>

#include <vector>

#include "base/InputError.h"
#include "codec/CodecTestImages.h"

namespace vicinity {
namespace {

using codec_test::constant_image;
using codec_test::gradient_image;
using codec_test::random_image;
using Bytes = std::vector<std::uint8_t>;

Bytes copy(std::span<const std::uint8_t> s) { return Bytes(s.begin(), s.end()); }

// A zstd frame made by libzstd's plain API (content size recorded) or streamed without one.
Bytes zstd_frame(const Bytes& content, bool record_size = true) {
  Bytes out(ZSTD_compressBound(content.size()));
  ZSTD_CCtx* c = ZSTD_createCCtx();
  ZSTD_CCtx_setParameter(c, ZSTD_c_contentSizeFlag, record_size ? 1 : 0);
  ZSTD_inBuffer in{content.data(), content.size(), 0};
  ZSTD_outBuffer o{out.data(), out.size(), 0};
  const std::size_t left = ZSTD_compressStream2(c, &o, &in, ZSTD_e_end);  // no pledged size: unknown unless flagged
  ZSTD_freeCCtx(c);
  EXPECT_EQ(left, 0u);
  out.resize(o.pos);
  return out;
}

TEST(ZstdCodec, RgbRoundTripIsBitExactForEveryFilterLevelAndShape) {
  ZstdDecoder decoder;
  for (const int level : {1, 3, 9, -1}) {
    ZstdEncoder encoder(level);
    for (const auto& [w, h] : {std::pair{1, 1}, {1, 5}, {5, 1}, {7, 3}, {129, 65}})
      for (const RowFilter f : kAllRowFilters)
        for (const Bytes& rgb : {random_image(w, h, 3), constant_image(w, h, 1, 2, 3), gradient_image(w, h)}) {
          const Bytes payload = copy(encoder.encode_rgb(rgb, w, h, f));
          EXPECT_EQ(decoder.decode_rgb(payload, w, h, f), rgb)
              << level << " " << row_filter_name(f) << " " << w << "x" << h;
        }
  }
}

TEST(ZstdCodec, PayloadIsOneZstdFrameOfTheResidualsWithItsSize) {
  const int w = 64, h = 40;
  const Bytes rgb = gradient_image(w, h);
  ZstdEncoder encoder;
  for (const RowFilter f : kAllRowFilters) {
    const Bytes payload = copy(encoder.encode_rgb(rgb, w, h, f));
    EXPECT_EQ(ZSTD_getFrameContentSize(payload.data(), payload.size()), rgb.size());
    EXPECT_EQ(ZSTD_findFrameCompressedSize(payload.data(), payload.size()), payload.size());
    Bytes residuals(rgb.size()), expected(rgb.size());
    ASSERT_EQ(ZSTD_decompress(residuals.data(), residuals.size(), payload.data(), payload.size()), rgb.size());
    apply_filter(f, rgb, w, h, expected);
    EXPECT_EQ(residuals, expected) << row_filter_name(f);
  }
}

TEST(ZstdCodec, LevelAndFilterChangeTheSizeNeverTheDecodedBytes) {
  const int w = 200, h = 120;
  Bytes rgb = gradient_image(w, h);
  for (std::size_t i = 0; i < rgb.size(); i += 97) rgb[i] ^= 0x5A;  // some noise
  ZstdDecoder decoder;
  std::vector<std::size_t> sizes;
  for (const int level : {1, 3, 19}) {
    ZstdEncoder encoder(level);
    EXPECT_EQ(encoder.level(), level);
    for (const RowFilter f : kAllRowFilters) {
      const Bytes payload = copy(encoder.encode_rgb(rgb, w, h, f));
      sizes.push_back(payload.size());
      EXPECT_EQ(decoder.decode_rgb(payload, w, h, f), rgb);
    }
  }
  // The filters do matter: on a gradient the predictors beat no filter.
  EXPECT_LT(sizes[static_cast<int>(RowFilter::paeth)], sizes[static_cast<int>(RowFilter::none)]);
}

TEST(ZstdCodec, BuffersAreReusedAcrossFramesOfChangingSize) {
  ZstdEncoder encoder;
  ZstdDecoder decoder;
  for (const auto& [w, h] : {std::pair{300, 200}, {10, 10}, {300, 200}, {301, 199}}) {
    const Bytes rgb = random_image(w, h, static_cast<std::uint32_t>(w + h));
    const auto payload = encoder.encode_rgb(rgb, w, h, RowFilter::up);
    EXPECT_EQ(decoder.decode_rgb(payload, w, h, RowFilter::up), rgb);
    const Bytes mask(std::size_t(w) * h, 7);
    EXPECT_EQ(decoder.decode_mask(encoder.encode_mask(mask), mask.size()), mask);
  }
}

TEST(ZstdCodec, MaskRoundTripIsTheRawCoverageBytes) {
  Bytes mask(321 * 77, 0);
  for (std::size_t i = 0; i < mask.size(); i += 13) mask[i] = static_cast<std::uint8_t>(i);
  ZstdEncoder encoder;
  const Bytes payload = copy(encoder.encode_mask(mask));
  EXPECT_LT(payload.size(), mask.size() / 4);
  Bytes plain(mask.size());
  ASSERT_EQ(ZSTD_decompress(plain.data(), plain.size(), payload.data(), payload.size()), mask.size());
  EXPECT_EQ(plain, mask);
  EXPECT_EQ(ZstdDecoder().decode_mask(payload, mask.size()), mask);
}

TEST(ZstdCodec, EmptyGarbageAndTruncatedPayloadsAreInputErrors) {
  const int w = 33, h = 9;
  const Bytes rgb = random_image(w, h, 11);
  ZstdEncoder encoder;
  ZstdDecoder decoder;
  const Bytes payload = copy(encoder.encode_rgb(rgb, w, h, RowFilter::paeth));
  EXPECT_THROW(decoder.decode_rgb({}, w, h, RowFilter::paeth), InputError);
  EXPECT_THROW(decoder.decode_rgb(random_image(20, 20, 5), w, h, RowFilter::paeth), InputError);
  for (std::size_t n = 0; n < payload.size(); ++n)
    EXPECT_THROW(decoder.decode_rgb(std::span(payload).first(n), w, h, RowFilter::paeth), InputError) << n;
  EXPECT_THROW(decoder.decode_mask(std::span(payload).first(payload.size() / 2), rgb.size()), InputError);
}

TEST(ZstdCodec, FlippedBytesNeverCrashAndGiveTheExpectedSizeOrAnInputError) {
  const int w = 40, h = 30;
  const Bytes rgb = gradient_image(w, h);
  ZstdEncoder encoder;
  ZstdDecoder decoder;
  const Bytes payload = copy(encoder.encode_rgb(rgb, w, h, RowFilter::left));
  int errors = 0;
  for (std::size_t i = 0; i < payload.size(); ++i)
    for (const std::uint8_t bit : {0x01, 0x80}) {
      Bytes bad = payload;
      bad[i] ^= bit;
      try {
        EXPECT_EQ(decoder.decode_rgb(bad, w, h, RowFilter::left).size(), rgb.size());
      } catch (const InputError&) {
        ++errors;
      }
    }
  EXPECT_GT(errors, 0);  // at least the header's flips are caught (there is no checksum)
}

TEST(ZstdCodec, WrongSizesTrailingBytesAndOtherFramesAreInputErrors) {
  ZstdDecoder decoder;
  const Bytes content(1000, 42);
  const Bytes sized = zstd_frame(content), unsized = zstd_frame(content, false);
  ASSERT_EQ(ZSTD_getFrameContentSize(unsized.data(), unsized.size()), ZSTD_CONTENTSIZE_UNKNOWN);
  EXPECT_EQ(decoder.decode_mask(sized, 1000), content);
  EXPECT_EQ(decoder.decode_mask(unsized, 1000), content);
  // Declared larger or smaller than expected; or unknown and then larger (decoding stops at the
  // expected size, never allocating more) or smaller.
  EXPECT_THROW(decoder.decode_mask(sized, 999), InputError);
  EXPECT_THROW(decoder.decode_mask(sized, 1001), InputError);
  EXPECT_THROW(decoder.decode_mask(unsized, 999), InputError);
  EXPECT_THROW(decoder.decode_mask(unsized, 1001), InputError);
  EXPECT_THROW(decoder.decode_mask(sized, 0), InputError);
  // A huge declared size with a small expected one is refused from the header alone.
  EXPECT_THROW(decoder.decode_mask(zstd_frame(Bytes(1 << 22, 0)), 1000), InputError);
  // An RGB frame for another size.
  EXPECT_THROW(decoder.decode_rgb(zstd_frame(Bytes(10 * 10 * 3, 1)), 10, 11, RowFilter::none), InputError);

  Bytes trailing = sized;
  trailing.push_back(0);
  EXPECT_THROW(decoder.decode_mask(trailing, 1000), InputError);
  Bytes two = zstd_frame(Bytes(500, 42));
  const Bytes second = zstd_frame(Bytes(500, 42));
  two.insert(two.end(), second.begin(), second.end());
  EXPECT_THROW(decoder.decode_mask(two, 1000), InputError);
  // A skippable frame (magic 0x184D2A50, little-endian length, then that many bytes).
  const Bytes skippable = {0x50, 0x2A, 0x4D, 0x18, 4, 0, 0, 0, 1, 2, 3, 4};
  EXPECT_THROW(decoder.decode_mask(skippable, 4), InputError);
}

TEST(ZstdCodec, BadDimensionsAndFiltersAreInputErrors) {
  ZstdDecoder decoder;
  const Bytes payload = zstd_frame(Bytes(12, 0));
  EXPECT_THROW(decoder.decode_rgb(payload, 0, 4, RowFilter::none), InputError);
  EXPECT_THROW(decoder.decode_rgb(payload, 2, -2, RowFilter::none), InputError);
  EXPECT_THROW(decoder.decode_rgb(payload, 1 << 20, 1 << 20, RowFilter::none), InputError);
  EXPECT_THROW(decoder.decode_rgb(payload, 2, 2, static_cast<RowFilter>(5)), InputError);
  EXPECT_EQ(decoder.decode_rgb(payload, 2, 2, RowFilter::up), Bytes(12, 0));
}

}  // namespace
}  // namespace vicinity
