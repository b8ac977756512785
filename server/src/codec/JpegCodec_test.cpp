// JpegCodec tests: the round trip of a smooth image within PSNR bounds that fall with quality,
// the decoder's dimensions, and bad input (garbage, truncated, flipped, bad quality).
#include "codec/JpegCodec.h"

#include <gtest/gtest.h>

#include <vector>

#include "base/InputError.h"
#include "codec/CodecTestImages.h"

namespace vicinity {
namespace {

using codec_test::psnr;
using codec_test::smooth_image;
using Bytes = std::vector<std::uint8_t>;

Bytes copy(std::span<const std::uint8_t> s) { return Bytes(s.begin(), s.end()); }

TEST(JpegCodec, SmoothImageRoundTripsWithinPsnrBounds) {
  const int w = 160, h = 90;
  const Bytes rgb = smooth_image(w, h);
  JpegEncoder encoder;
  JpegDecoder decoder;
  std::size_t previous_size = 0;
  double previous_psnr = 0;
  // Named bounds, measured with margin: 4:2:0 JPEG of this smooth image gives 40+ dB at q 95.
  for (const auto& [quality, min_psnr] : {std::pair{50, 32.0}, {75, 34.0}, {95, 38.0}}) {
    const Bytes jpeg = copy(encoder.encode(rgb, w, h, quality));
    ASSERT_GE(jpeg.size(), 4u);
    EXPECT_EQ(jpeg[0], 0xFF);  // SOI
    EXPECT_EQ(jpeg[1], 0xD8);
    int dw = 0, dh = 0;
    const Bytes back = decoder.decode(jpeg, dw, dh);
    EXPECT_EQ(dw, w);
    EXPECT_EQ(dh, h);
    ASSERT_EQ(back.size(), rgb.size());
    const double p = psnr(rgb, back);
    EXPECT_GT(p, min_psnr) << "quality " << quality;
    EXPECT_GT(jpeg.size(), previous_size) << "quality " << quality;
    EXPECT_GT(p, previous_psnr) << "quality " << quality;
    previous_size = jpeg.size();
    previous_psnr = p;
  }
}

TEST(JpegCodec, OddSizesAndOneByOne) {
  JpegEncoder encoder;
  JpegDecoder decoder;
  for (const auto& [w, h] : {std::pair{1, 1}, {3, 7}, {17, 5}}) {
    const Bytes rgb = smooth_image(w, h);
    int dw = 0, dh = 0;
    const Bytes back = decoder.decode(encoder.encode(rgb, w, h, 90), dw, dh);
    EXPECT_EQ(dw, w);
    EXPECT_EQ(dh, h);
    EXPECT_EQ(back.size(), rgb.size());
  }
}

TEST(JpegCodec, BadQualityIsAnInputError) {
  JpegEncoder encoder;
  const Bytes rgb = smooth_image(8, 8);
  EXPECT_THROW(encoder.encode(rgb, 8, 8, 0), InputError);
  EXPECT_THROW(encoder.encode(rgb, 8, 8, 101), InputError);
}

TEST(JpegCodec, GarbageTruncatedAndFlippedInputNeverCrashes) {
  JpegEncoder encoder;
  JpegDecoder decoder;
  const int w = 48, h = 32;
  const Bytes jpeg = copy(encoder.encode(smooth_image(w, h), w, h, 80));
  int dw = 0, dh = 0;
  EXPECT_THROW(decoder.decode({}, dw, dh), InputError);
  EXPECT_THROW(decoder.decode(Bytes(100, 0x42), dw, dh), InputError);
  for (const std::size_t n : {std::size_t{2}, std::size_t{20}, jpeg.size() / 2, jpeg.size() - 3})
    EXPECT_THROW(decoder.decode(std::span(jpeg).first(n), dw, dh), InputError) << n;
  for (std::size_t i = 0; i < jpeg.size(); i += 3) {
    Bytes bad = jpeg;
    bad[i] ^= 0xFF;
    try {
      const Bytes back = decoder.decode(bad, dw, dh);
      EXPECT_EQ(back.size(), std::size_t(dw) * dh * 3);
    } catch (const InputError&) {
    }
  }
}

}  // namespace
}  // namespace vicinity
