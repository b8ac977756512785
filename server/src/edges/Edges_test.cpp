#include "edges/Edges.h"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

namespace vicinity {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

struct Image {
  int w, h;
  std::vector<float> depth;
  Image(int w_, int h_, float d) : w(w_), h(h_), depth(static_cast<std::size_t>(w_) * h_, d) {}
  float& at(int x, int y) { return depth[static_cast<std::size_t>(y) * w + x]; }
  std::vector<std::uint8_t> edges(float threshold, bool graded = false, int kernel = 3) const {
    std::vector<std::uint8_t> out(depth.size());
    detect_edges(depth, w, h, threshold, graded, kernel, out);
    return out;
  }
};

// Left half at depth 10, right half at 10 + step: only the first far column responds, with
// 3 * step (three near neighbours), so it is an edge exactly when 3 * step > threshold.
Image step_image(float step) {
  Image img(20, 10, 10.f);
  for (int y = 0; y < img.h; ++y)
    for (int x = 10; x < img.w; ++x) img.at(x, y) = 10.f + step;
  return img;
}

TEST(Edges, StepIsAnEdgeBelowThresholdOnlyAndOnePixelWide) {
  const Image img = step_image(0.5f);
  const auto below = img.edges(1.4f), above = img.edges(1.6f);
  for (int y = 0; y < img.h; ++y)
    for (int x = 0; x < img.w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * img.w + x;
      EXPECT_EQ(below[i], x == 10 ? 255 : 0) << x << "," << y;  // far side only: no double line
      EXPECT_EQ(above[i], 0) << x << "," << y;
    }
}

TEST(Edges, BackgroundNextToForegroundIsMaximalAndNeverNaN) {
  Image img(8, 8, kInf);
  img.at(3, 3) = 5.f;
  const auto e = img.edges(1e30f, true);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const bool neighbour = std::max(std::abs(x - 3), std::abs(y - 3)) == 1;
      EXPECT_EQ(e[static_cast<std::size_t>(y) * 8 + x], neighbour ? 255 : 0) << x << "," << y;
    }
}

TEST(Edges, ConstantDepthHasNoEdges) {
  const Image img(16, 16, 3.f);
  for (std::uint8_t v : img.edges(0.f)) EXPECT_EQ(v, 0);
}

TEST(Edges, GradedIntensityGrowsWithTheStep) {
  std::uint8_t previous = 0;
  for (float step : {1.1f, 1.5f, 2.f, 3.f, 4.f}) {
    const auto e = step_image(step).edges(3.f, true);  // response 3 * step, threshold 3
    const std::uint8_t v = e[5 * 20 + 10];
    EXPECT_GT(v, previous) << step;
    previous = v;
  }
  EXPECT_EQ(previous, 255);  // 4x the threshold and beyond: full
}

TEST(Edges, FiveByFiveKernelMarksTwoColumns) {
  const auto e = step_image(1.f).edges(2.5f, false, 5);
  // Column 10 sees 10 near neighbours (response 10), column 11 sees 5 (response 5).
  for (int x = 0; x < 20; ++x) EXPECT_EQ(e[5 * 20 + x], (x == 10 || x == 11) ? 255 : 0) << x;
}

TEST(Edges, ImageBordersRepeatAndTinyImagesWork) {
  Image one(1, 1, 2.f);
  EXPECT_EQ(one.edges(0.f)[0], 0);
  Image col(1, 5, 2.f);
  col.at(0, 2) = 4.f;
  const auto e = col.edges(1.f);
  EXPECT_EQ(e[2], 255);  // the rows above and below are 2 nearer (columns repeat): response 12
  EXPECT_EQ(e[1], 0);
}

TEST(Edges, DownsampleAveragesCoverage) {
  std::vector<std::uint8_t> fine = {255, 0, 0, 0, 255, 255, 255, 255};  // 4x2, factor 2 -> 2x1
  std::vector<std::uint8_t> coarse(2);
  downsample_mask(fine, 2, 1, 2, coarse);
  EXPECT_EQ(coarse[0], 191);  // (255 + 0 + 255 + 255) / 4, rounded
  EXPECT_EQ(coarse[1], 128);  // (0 + 0 + 255 + 255) / 4, rounded
}

}  // namespace
}  // namespace vicinity
