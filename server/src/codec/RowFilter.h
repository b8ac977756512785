// RowFilter: the per-byte predictors applied to a frame before zstd, PNG's five (ISO 15948 sec. 9)
// on interleaved 8-bit RGB (3 bytes per pixel), one filter for the whole frame. A residual is
// the byte minus its prediction from the byte to the left (a, same channel), above (b) and
// above-left (c), mod 256; outside the image a, b and c are 0. The filter never changes what a
// frame decodes to, only how well zstd compresses it (docs/CODEC.md has the measurements).
//
// The numeric values are the wire values: the protobuf enum uses the same numbers, and the
// filter id travels in the message, never in the compressed payload.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace vicinity {

enum class RowFilter : std::uint8_t { none = 0, left = 1, up = 2, average = 3, paeth = 4 };

inline constexpr RowFilter kAllRowFilters[] = {RowFilter::none, RowFilter::left, RowFilter::up, RowFilter::average,
                                               RowFilter::paeth};

// The filter for frames, chosen with bench_codec on real 1280x720 renders (docs/CODEC.md,
// docs/BENCHMARKS.md): with zstd level 1, `up` is within 0.2% of the smallest filtered frame on
// the demo scene (paeth) and 1.5% of the smallest on 1M random spheres (no filter), encodes as
// fast as any (1.1-2.2 ms a frame), and is the cheapest to undo: one vectorisable add of the row
// above, where paeth, average and left are a serial dependency on the byte just decoded (paeth
// decodes 9-13x slower), which matters most in the browser's decoder.
inline constexpr RowFilter kDefaultFrameFilter = RowFilter::up;

// The filter with this wire value; nullopt for a value no filter has (a corrupt or newer message).
std::optional<RowFilter> row_filter_from_wire(std::uint32_t value);
// "none", "left", "up", "average", "paeth".
std::string_view row_filter_name(RowFilter filter);

// Residuals of a width x height RGB image: rgb.size() == out.size() == width * height * 3
// (checked). Allocation-free and vectorised; rgb and out must not overlap.
void apply_filter(RowFilter filter, std::span<const std::uint8_t> rgb, int width, int height,
                  std::span<std::uint8_t> out);

// The inverse: apply_filter's residuals back to the image, bit-exactly. Sizes as above (checked);
// a filter value outside the enum (e.g. cast from an untrusted message) is an InputError.
void undo_filter(RowFilter filter, std::span<const std::uint8_t> residuals, int width, int height,
                 std::span<std::uint8_t> out);

}  // namespace vicinity
