// RowFilter: PNG's predictors on RGB8, the encode side written so GCC vectorises every row loop
// at the baseline x86-64 ISA (SSE2): restrict pointers, no branches inside a row, and the first
// pixel of a row (whose left neighbour is outside) peeled off. Paeth works in 16-bit lanes, the
// narrowest that holds a + b - 2c without overflow. Undoing left, average and paeth depends on
// the byte just decoded, so those loops are serial; only decoders (tests, tools) run them.
#include "codec/RowFilter.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "base/Check.h"
#include "base/InputError.h"

namespace vicinity {

namespace {

constexpr int kBpp = 3;  // bytes per pixel, and the distance to the left neighbour

using Byte = std::uint8_t;

inline Byte paeth_predict(int a, int b, int c) {
  const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);
  return static_cast<Byte>(pa <= pb && pa <= pc ? a : (pb <= pc ? b : c));
}

// The same in 16-bit arithmetic, for the vectorised loop (identical results for bytes).
inline Byte paeth_predict16(std::int16_t a, std::int16_t b, std::int16_t c) {
  const std::int16_t bc = static_cast<std::int16_t>(b - c), ac = static_cast<std::int16_t>(a - c);
  const std::int16_t pa = static_cast<std::int16_t>(bc < 0 ? -bc : bc);
  const std::int16_t pb = static_cast<std::int16_t>(ac < 0 ? -ac : ac);
  const std::int16_t sum = static_cast<std::int16_t>(bc + ac);
  const std::int16_t pc = static_cast<std::int16_t>(sum < 0 ? -sum : sum);
  const std::int16_t pick_bc = pb <= pc ? b : c;
  return static_cast<Byte>(pa <= pb && pa <= pc ? a : pick_bc);
}

// --- encode: one row; prev is the row above, or nullptr for the first row (all zeros) ---

void left_row(const Byte* __restrict cur, Byte* __restrict out, std::size_t n) {
  for (std::size_t i = 0; i < kBpp && i < n; ++i) out[i] = cur[i];
  for (std::size_t i = kBpp; i < n; ++i) out[i] = static_cast<Byte>(cur[i] - cur[i - kBpp]);
}

void up_row(const Byte* __restrict cur, const Byte* __restrict prev, Byte* __restrict out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<Byte>(cur[i] - prev[i]);
}

void average_first_row(const Byte* __restrict cur, Byte* __restrict out, std::size_t n) {
  for (std::size_t i = 0; i < kBpp && i < n; ++i) out[i] = cur[i];
  for (std::size_t i = kBpp; i < n; ++i) out[i] = static_cast<Byte>(cur[i] - (cur[i - kBpp] >> 1));
}

void average_row(const Byte* __restrict cur, const Byte* __restrict prev, Byte* __restrict out, std::size_t n) {
  for (std::size_t i = 0; i < kBpp && i < n; ++i) out[i] = static_cast<Byte>(cur[i] - (prev[i] >> 1));
  for (std::size_t i = kBpp; i < n; ++i) {
    const unsigned sum = unsigned{cur[i - kBpp]} + unsigned{prev[i]};
    out[i] = static_cast<Byte>(cur[i] - static_cast<Byte>(sum >> 1));
  }
}

// With the row above, a = c = 0 at the first pixel, so Paeth predicts b there (PNG's rule).
// (The first row, b = c = 0, predicts a everywhere: it is the left filter.)
void paeth_row(const Byte* __restrict cur, const Byte* __restrict prev, Byte* __restrict out, std::size_t n) {
  for (std::size_t i = 0; i < kBpp && i < n; ++i) out[i] = static_cast<Byte>(cur[i] - prev[i]);
  for (std::size_t i = kBpp; i < n; ++i)
    out[i] = static_cast<Byte>(cur[i] - paeth_predict16(cur[i - kBpp], prev[i], prev[i - kBpp]));
}

// --- decode: out holds the decoded rows so far; res and out of the same row ---

void undo_left_row(const Byte* res, Byte* out, std::size_t n) {
  for (std::size_t i = 0; i < kBpp && i < n; ++i) out[i] = res[i];
  for (std::size_t i = kBpp; i < n; ++i) out[i] = static_cast<Byte>(res[i] + out[i - kBpp]);
}

void undo_up_row(const Byte* __restrict res, const Byte* __restrict prev, Byte* __restrict out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<Byte>(res[i] + prev[i]);
}

void undo_average_row(const Byte* res, const Byte* prev, Byte* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned a = i >= kBpp ? out[i - kBpp] : 0u, b = prev ? prev[i] : 0u;
    out[i] = static_cast<Byte>(res[i] + ((a + b) >> 1));
  }
}

void undo_paeth_row(const Byte* res, const Byte* prev, Byte* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const int a = i >= kBpp ? out[i - kBpp] : 0, b = prev[i], c = i >= kBpp ? prev[i - kBpp] : 0;
    out[i] = static_cast<Byte>(res[i] + paeth_predict(a, b, c));
  }
}

void check_sizes(std::span<const Byte> in, int width, int height, std::span<Byte> out) {
  VICINITY_CHECK(width > 0 && height > 0);
  const std::size_t expected = std::size_t(width) * std::size_t(height) * kBpp;
  VICINITY_CHECK_EQ(in.size(), expected);
  VICINITY_CHECK_EQ(out.size(), expected);
}

}  // namespace

std::optional<RowFilter> row_filter_from_wire(std::uint32_t value) {
  if (value > static_cast<std::uint32_t>(RowFilter::paeth)) return std::nullopt;
  return static_cast<RowFilter>(value);
}

std::string_view row_filter_name(RowFilter filter) {
  switch (filter) {
    case RowFilter::none: return "none";
    case RowFilter::left: return "left";
    case RowFilter::up: return "up";
    case RowFilter::average: return "average";
    case RowFilter::paeth: return "paeth";
  }
  return "unknown";
}

void apply_filter(RowFilter filter, std::span<const std::uint8_t> rgb, int width, int height,
                  std::span<std::uint8_t> out) {
  check_sizes(rgb, width, height, out);
  VICINITY_CHECK(row_filter_from_wire(static_cast<std::uint32_t>(filter)).has_value());
  const std::size_t stride = std::size_t(width) * kBpp;
  if (filter == RowFilter::none) {
    std::memcpy(out.data(), rgb.data(), rgb.size());
    return;
  }
  for (int y = 0; y < height; ++y) {
    const Byte* cur = rgb.data() + std::size_t(y) * stride;
    const Byte* prev = y > 0 ? cur - stride : nullptr;
    Byte* row_out = out.data() + std::size_t(y) * stride;
    switch (filter) {
      case RowFilter::none: break;
      case RowFilter::left: left_row(cur, row_out, stride); break;
      case RowFilter::up:
        if (prev) up_row(cur, prev, row_out, stride);
        else std::memcpy(row_out, cur, stride);
        break;
      case RowFilter::average:
        if (prev) average_row(cur, prev, row_out, stride);
        else average_first_row(cur, row_out, stride);
        break;
      case RowFilter::paeth:
        if (prev) paeth_row(cur, prev, row_out, stride);
        else left_row(cur, row_out, stride);
        break;
    }
  }
}

void undo_filter(RowFilter filter, std::span<const std::uint8_t> residuals, int width, int height,
                 std::span<std::uint8_t> out) {
  if (!row_filter_from_wire(static_cast<std::uint32_t>(filter)))
    throw InputError("frame: unknown row filter " + std::to_string(static_cast<unsigned>(filter)));
  check_sizes(residuals, width, height, out);
  const std::size_t stride = std::size_t(width) * kBpp;
  if (filter == RowFilter::none) {
    std::memcpy(out.data(), residuals.data(), residuals.size());
    return;
  }
  for (int y = 0; y < height; ++y) {
    const Byte* res = residuals.data() + std::size_t(y) * stride;
    Byte* row_out = out.data() + std::size_t(y) * stride;
    const Byte* prev = y > 0 ? row_out - stride : nullptr;
    switch (filter) {
      case RowFilter::none: break;
      case RowFilter::left: undo_left_row(res, row_out, stride); break;
      case RowFilter::up:
        if (prev) undo_up_row(res, prev, row_out, stride);
        else std::memcpy(row_out, res, stride);
        break;
      case RowFilter::average: undo_average_row(res, prev, row_out, stride); break;
      case RowFilter::paeth:
        if (prev) undo_paeth_row(res, prev, row_out, stride);
        else undo_left_row(res, row_out, stride);
        break;
    }
  }
}

}  // namespace vicinity
