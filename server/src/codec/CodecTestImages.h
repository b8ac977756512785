// Test images shared by the codec suites: deterministic random, constant, gradient and smooth
// RGB8 images of any size (including 1x1 and odd widths), and the error measures the tests bound.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <random>
#include <vector>

namespace vicinity::codec_test {

inline std::vector<std::uint8_t> random_image(int w, int h, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> rgb(std::size_t(w) * h * 3);
  for (auto& v : rgb) v = static_cast<std::uint8_t>(rng() >> 24);
  return rgb;
}

inline std::vector<std::uint8_t> constant_image(int w, int h, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  std::vector<std::uint8_t> rgb(std::size_t(w) * h * 3);
  for (std::size_t p = 0; p < rgb.size(); p += 3) rgb[p] = r, rgb[p + 1] = g, rgb[p + 2] = b;
  return rgb;
}

// Wraps around (x*3 + y*5 mod 256 and so on), so every filter sees large and wrapping residuals.
inline std::vector<std::uint8_t> gradient_image(int w, int h) {
  std::vector<std::uint8_t> rgb(std::size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &rgb[(std::size_t(y) * w + x) * 3];
      p[0] = static_cast<std::uint8_t>(x * 3 + y * 5);
      p[1] = static_cast<std::uint8_t>(255 - x * 7 + y);
      p[2] = static_cast<std::uint8_t>(x * y);
    }
  return rgb;
}

// Slowly varying in both directions: what JPEG is good at.
inline std::vector<std::uint8_t> smooth_image(int w, int h) {
  std::vector<std::uint8_t> rgb(std::size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &rgb[(std::size_t(y) * w + x) * 3];
      p[0] = static_cast<std::uint8_t>(128 + 100 * std::sin(x * 0.05));
      p[1] = static_cast<std::uint8_t>(128 + 100 * std::cos(y * 0.07));
      p[2] = static_cast<std::uint8_t>(60 + (x + y) * 120 / (w + h));
    }
  return rgb;
}

inline double psnr(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  double se = 0;
  for (std::size_t i = 0; i < a.size(); ++i) se += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
  if (se == 0) return std::numeric_limits<double>::infinity();
  return 10 * std::log10(255.0 * 255.0 / (se / static_cast<double>(a.size())));
}

}  // namespace vicinity::codec_test
