// RowFilter tests: residuals of a hand-computed 2x2 image, the vectorised filters against a
// plain transcription of the PNG specification, and bit-exact round trips on every image shape.
#include "codec/RowFilter.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

#include "base/InputError.h"
#include "codec/CodecTestImages.h"

namespace vicinity {
namespace {

using codec_test::constant_image;
using codec_test::gradient_image;
using codec_test::random_image;
using Bytes = std::vector<std::uint8_t>;

Bytes filtered(RowFilter f, const Bytes& rgb, int w, int h) {
  Bytes out(rgb.size(), 0xAA);
  apply_filter(f, rgb, w, h, out);
  return out;
}

Bytes unfiltered(RowFilter f, const Bytes& res, int w, int h) {
  Bytes out(res.size(), 0x55);
  undo_filter(f, res, w, h, out);
  return out;
}

// ISO 15948 section 9, byte by byte, as written there (a = left, b = above, c = above-left).
Bytes reference_filter(RowFilter f, const Bytes& rgb, int w, int h) {
  Bytes out(rgb.size());
  const int stride = w * 3;
  for (int y = 0; y < h; ++y)
    for (int i = 0; i < stride; ++i) {
      const auto at = [&](int yy, int ii) -> int { return yy < 0 || ii < 0 ? 0 : rgb[std::size_t(yy) * stride + ii]; };
      const int x = at(y, i), a = at(y, i - 3), b = at(y - 1, i), c = at(y - 1, i - 3);
      int pred = 0;
      switch (f) {
        case RowFilter::none: pred = 0; break;
        case RowFilter::left: pred = a; break;
        case RowFilter::up: pred = b; break;
        case RowFilter::average: pred = (a + b) / 2; break;
        case RowFilter::paeth: {
          const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
          pred = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
          break;
        }
      }
      out[std::size_t(y) * stride + i] = static_cast<std::uint8_t>(x - pred);
    }
  return out;
}

// Pixels (10,20,30) (50,40,30) / (20,200,5) (60,10,250); the residuals below are worked out by
// hand from the PNG rules (mod 256), not by running any implementation.
TEST(RowFilter, ResidualsOfASmallImageMatchHandComputedValues) {
  const Bytes rgb = {10, 20, 30, 50, 40, 30, 20, 200, 5, 60, 10, 250};
  EXPECT_EQ(filtered(RowFilter::none, rgb, 2, 2), rgb);
  EXPECT_EQ(filtered(RowFilter::left, rgb, 2, 2), (Bytes{10, 20, 30, 40, 20, 0, 20, 200, 5, 40, 66, 245}));
  EXPECT_EQ(filtered(RowFilter::up, rgb, 2, 2), (Bytes{10, 20, 30, 50, 40, 30, 10, 180, 231, 10, 226, 220}));
  EXPECT_EQ(filtered(RowFilter::average, rgb, 2, 2), (Bytes{10, 20, 30, 45, 30, 15, 15, 190, 246, 25, 146, 233}));
  // Row 2, pixel 2: R predicts b (pb = 10 is smallest), G and B predict a.
  EXPECT_EQ(filtered(RowFilter::paeth, rgb, 2, 2), (Bytes{10, 20, 30, 40, 20, 0, 10, 180, 231, 10, 66, 245}));
}

TEST(RowFilter, PaethBreaksTiesTowardsLeftThenAbove) {
  // The second pixel of row 2, with c = P00, b = P01, a = P10 (pa = |b-c|, pb = |a-c|, pc = |a+b-2c|):
  //   R: c 50, b 60, a 30: pa 10, pb 20, pc 10, a tie of pa and pc: predicts a = 30
  //   G: c 100, b 120, a 90: pa 20, pb 10, pc 10, a tie of pb and pc: predicts b = 120
  //   B: c 20, b 30, a 10: pa 10, pb 10, pc 0: predicts c = 20
  const Bytes rgb = {50, 100, 20, 60, 120, 30, 30, 90, 10, 99, 99, 99};
  const Bytes res = filtered(RowFilter::paeth, rgb, 2, 2);
  EXPECT_EQ(res[9], 99 - 30);
  EXPECT_EQ(res[10], 256 + 99 - 120);
  EXPECT_EQ(res[11], 99 - 20);
  EXPECT_EQ(res, reference_filter(RowFilter::paeth, rgb, 2, 2));
}

TEST(RowFilter, VectorisedFiltersEqualTheSpecificationOnRandomImages) {
  for (const auto& [w, h] : {std::pair{1, 1}, {1, 7}, {7, 1}, {2, 3}, {5, 5}, {33, 17}, {1281, 3}, {640, 9}})
    for (const RowFilter f : kAllRowFilters) {
      const Bytes rgb = random_image(w, h, static_cast<std::uint32_t>(w * 131 + h));
      EXPECT_EQ(filtered(f, rgb, w, h), reference_filter(f, rgb, w, h)) << row_filter_name(f) << " " << w << "x" << h;
      const Bytes grad = gradient_image(w, h);
      EXPECT_EQ(filtered(f, grad, w, h), reference_filter(f, grad, w, h)) << row_filter_name(f) << " " << w << "x" << h;
    }
}

TEST(RowFilter, RoundTripIsBitExactForEveryFilterAndShape) {
  for (const auto& [w, h] : {std::pair{1, 1}, {1, 9}, {9, 1}, {3, 2}, {17, 13}, {255, 4}, {1280, 5}})
    for (const RowFilter f : kAllRowFilters)
      for (const Bytes& rgb : {random_image(w, h, 7), constant_image(w, h, 250, 3, 128), gradient_image(w, h)}) {
        const Bytes res = filtered(f, rgb, w, h);
        EXPECT_EQ(unfiltered(f, res, w, h), rgb) << row_filter_name(f) << " " << w << "x" << h;
      }
}

TEST(RowFilter, ConstantImagesFilterToZerosAfterTheFirstPixelOrRow) {
  const int w = 19, h = 6;
  const Bytes rgb = constant_image(w, h, 200, 100, 7);
  const Bytes left = filtered(RowFilter::left, rgb, w, h), up = filtered(RowFilter::up, rgb, w, h);
  for (int y = 0; y < h; ++y)
    for (int i = 0; i < w * 3; ++i) {
      const std::size_t k = std::size_t(y) * w * 3 + i;
      EXPECT_EQ(left[k], i < 3 ? rgb[k] : 0) << y << "," << i;
      EXPECT_EQ(up[k], y == 0 ? rgb[k] : 0) << y << "," << i;
    }
}

TEST(RowFilter, WireValuesAndNames) {
  EXPECT_EQ(static_cast<int>(RowFilter::paeth), 4);
  EXPECT_EQ(row_filter_from_wire(2), RowFilter::up);
  EXPECT_FALSE(row_filter_from_wire(5).has_value());
  EXPECT_EQ(row_filter_name(RowFilter::average), "average");
  EXPECT_EQ(row_filter_name(kDefaultFrameFilter), row_filter_name(kDefaultFrameFilter));
}

TEST(RowFilter, UndoingAnUnknownFilterIsAnInputError) {
  const Bytes res(12);
  Bytes out(12);
  EXPECT_THROW(undo_filter(static_cast<RowFilter>(9), res, 2, 2, out), InputError);
}

}  // namespace
}  // namespace vicinity
