#include "edges/Edges.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "base/Check.h"

namespace vicinity {

namespace {

// Positive part of centre - neighbour. For two background (+inf) pixels the difference is NaN,
// and NaN > 0 is false, so it selects 0: no NaN ever reaches a sum. The subtraction is done
// unconditionally so the compiler may vectorise (it will not hoist it out of a branch).
inline float positive_difference(float centre, float neighbour) {
  const float d = centre - neighbour;
  return d > 0.f ? d : 0.f;
}

// sum[x] += max(0, centre[x] - row[x + dx]) for dx in [-R, R], over [begin, end). The centre
// pixel itself may be among them: it contributes 0. restrict lets the loop vectorise without
// runtime alias checks.
template <int R>
inline void accumulate_row(float* __restrict sum, const float* __restrict centre, const float* __restrict row, int begin,
                           int end) {
  for (int x = begin; x < end; ++x) {
    float s = sum[x];
    for (int dx = -R; dx <= R; ++dx) s += positive_difference(centre[x], row[x + dx]);
    sum[x] = s;
  }
}

// The same at the left and right borders, where columns outside the image repeat the border one.
template <int R>
inline void accumulate_row_clamped(float* sum, const float* centre, const float* row, int begin, int end, int width) {
  for (int x = begin; x < end; ++x)
    for (int dx = -R; dx <= R; ++dx) sum[x] += positive_difference(centre[x], row[std::clamp(x + dx, 0, width - 1)]);
}

// 0 at or below the threshold; 255, or for graded edges 0 at the threshold rising to 255 at 4x it.
// Branch-free so the per-pixel loop vectorises too; an infinite response (background next to
// foreground) is full intensity, and a zero threshold makes every positive response full.
void to_intensity(const float* __restrict sums, std::uint8_t* __restrict out, int width, float threshold, bool graded) {
  if (!graded) {
    for (int x = 0; x < width; ++x) out[x] = sums[x] > threshold ? 255 : 0;
    return;
  }
  const float scale = threshold > 0.f ? 255.f / (3.f * threshold) : std::numeric_limits<float>::infinity();
  for (int x = 0; x < width; ++x) {
    const float level = std::min(255.f, (sums[x] - threshold) * scale);
    out[x] = sums[x] > threshold ? static_cast<std::uint8_t>(level + 0.5f) : 0;
  }
}

// One row at a time: for each row of the kernel, one contiguous loop over x adds the positive
// differences to its 2R+1 neighbours in that row into a row of sums. Every loop is branch-free
// and vectorises (the 2 ms-per-720p-frame budget needs that).
template <int R>
void detect(std::span<const float> depth, int width, int height, float threshold, bool graded, std::span<std::uint8_t> out) {
  std::vector<float> sums(static_cast<std::size_t>(width));
  const int inner_begin = std::min(R, width), inner_end = std::max(inner_begin, width - R);
  for (int y = 0; y < height; ++y) {
    const float* centre = depth.data() + static_cast<std::size_t>(y) * width;
    std::fill(sums.begin(), sums.end(), 0.f);
    for (int dy = -R; dy <= R; ++dy) {
      // Rows outside the image repeat the border row (a repeated pixel differs by 0 from itself).
      const float* row = depth.data() + static_cast<std::size_t>(std::clamp(y + dy, 0, height - 1)) * width;
      accumulate_row<R>(sums.data(), centre, row, inner_begin, inner_end);
      accumulate_row_clamped<R>(sums.data(), centre, row, 0, inner_begin, width);
      accumulate_row_clamped<R>(sums.data(), centre, row, inner_end, width, width);
    }
    to_intensity(sums.data(), out.data() + static_cast<std::size_t>(y) * width, width, threshold, graded);
  }
}

}  // namespace

void detect_edges(std::span<const float> depth, int width, int height, float threshold, bool graded, int kernel,
                  std::span<std::uint8_t> out) {
  VICINITY_CHECK_EQ(depth.size(), static_cast<std::size_t>(width) * height);
  VICINITY_CHECK_EQ(out.size(), depth.size());
  VICINITY_CHECK(kernel == 3 || kernel == 5);
  if (width <= 0 || height <= 0) return;
  if (kernel == 3) detect<1>(depth, width, height, threshold, graded, out);
  else detect<2>(depth, width, height, threshold, graded, out);
}

void downsample_mask(std::span<const std::uint8_t> fine, int width, int height, int factor, std::span<std::uint8_t> out) {
  VICINITY_CHECK_EQ(fine.size(), static_cast<std::size_t>(width) * factor * height * factor);
  VICINITY_CHECK_EQ(out.size(), static_cast<std::size_t>(width) * height);
  const int fine_width = width * factor, samples = factor * factor;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      int sum = 0;
      for (int sy = 0; sy < factor; ++sy)
        for (int sx = 0; sx < factor; ++sx) sum += fine[static_cast<std::size_t>(y * factor + sy) * fine_width + x * factor + sx];
      out[static_cast<std::size_t>(y) * width + x] = static_cast<std::uint8_t>((sum + samples / 2) / samples);
    }
}

}  // namespace vicinity
