// Colour maps: how an attribute value becomes a colour. Owns the named maps (matplotlib's
// perceptually uniform viridis/magma/inferno/plasma/cividis, Moreland's coolwarm, a grey ramp),
// the sRGB transfer functions, ColorMapping (range, scale and the colours for NaN and
// out-of-range values) and ColorLut, its per-frame table for the shading loop.
//
// The maps are published in sRGB; the renderer shades in linear light, so ColorMapping and
// ColorLut hand out linear rgb and the conversion happens once per colour, not per pixel.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <vector>
#include <span>
#include <string_view>

#include "math/Vec3.h"

namespace vicinity {

enum class ColorMapKind { Viridis, Magma, Inferno, Plasma, Cividis, Coolwarm, Grey };

// "viridis", "magma", ... in any case; "gray" is accepted for Grey. nullopt for anything else.
std::optional<ColorMapKind> colormap_from_name(std::string_view name);
// For messages that list the choices (e.g. an unknown --colormap).
inline constexpr std::string_view kColorMapNames = "viridis, magma, inferno, plasma, cividis, coolwarm, grey";
std::string_view colormap_name(ColorMapKind kind);

// Entries of every tabulated map; entry i is the colour at t = i / (kColorMapEntries - 1).
inline constexpr int kColorMapEntries = 256;
// The published sRGB table of a map (kColorMapEntries entries); empty for Grey, which is the
// identity ramp and needs none. Defined in ColorMapTables.cpp, which says where the data is from.
std::span<const Vec3f> colormap_table(ColorMapKind kind);

// sRGB colour in [0, 1] of a map at t in [0, 1] (clamped; NaN t -> t = 0), linear
// interpolation between the table's entries, so t = i / 255 gives entry i exactly.
Vec3f colormap_srgb(ColorMapKind kind, float t);

// sRGB <-> linear transfer functions (IEC 61966-2-1, the exact piecewise formula), per channel.
// Computed in double so a round trip is exact to float precision. Values outside [0, 1] follow
// the same formula (the linear segment below 0), NaN stays NaN.
float srgb_to_linear(float c);
float linear_to_srgb(float c);
Vec3f srgb_to_linear(const Vec3f& c);
Vec3f linear_to_srgb(const Vec3f& c);

// How an attribute value becomes a colour: a map over [lo, hi], linear or log10 scale, with a
// colour for NaN and optional colours for values below lo / above hi (if absent: clamp to the ends).
//
// Below / above mean beyond the lo / hi end of the map (t < 0 / t > 1). With lo > hi the range
// is reversed: lo still gets the map's first colour, so "below" is then value > lo.
// Degenerate ranges, which auto-ranging produces for a constant attribute, never give NaN:
//   - lo == hi, or a bound that is NaN or infinite: every finite value maps to the middle of the
//     map (t = 0.5); -inf / +inf are below / above.
//   - log scale: values <= 0 have log10 = -inf, so they are below (beyond hi if lo > hi). A bound
//     <= 0 has no logarithm; it is replaced by the other bound / 10^kLogFallbackDecades, so the
//     map covers that many decades below the positive bound. With both bounds <= 0 the range is
//     degenerate as above.
// The colours (nan_srgb, below_srgb, above_srgb) are taken clamped to [0, 1], NaN channels as 0.
struct ColorMapping {
  static constexpr double kLogFallbackDecades = 6;

  ColorMapKind kind = ColorMapKind::Viridis;
  float lo = 0.f, hi = 1.f;
  bool log_scale = false;         // values <= 0 are "below" in log scale
  Vec3f nan_srgb{1.f, 0.f, 1.f};  // magenta, as ParaView's NaN colour
  std::optional<Vec3f> below_srgb, above_srgb;
  // Non-empty: a categorical attribute's colours (CategoricalColors.h), one per label; value i
  // (an integer) gets category_srgb[i], anything else the NaN colour, and kind, range and scale
  // are unused.
  std::vector<Vec3f> category_srgb{};

  // LINEAR rgb of a value (the renderer shades in linear light). Finite and in [0, 1] for any
  // input: NaN, +-inf, denormals, lo == hi, lo > hi, log scale with lo <= 0.
  Vec3f linear_rgb(float value) const;
};

// Where a value falls on a ColorMapping's range: t(lo) = 0, t(hi) = 1, outside [0, 1] beyond
// the ends. The one place that turns a value into t, shared by ColorMapping::linear_rgb and
// ColorLut::lookup so the two can only differ by the LUT's quantisation. Computed in double:
// with float bounds and values, (s - a) / (b - a) can neither overflow nor divide by zero.
class ColorRange {
 public:
  explicit ColorRange(const ColorMapping& mapping);

  // t of a value that is not NaN: finite for finite values, +-inf for infinities and (log
  // scale) values <= 0. Never NaN. t(hi) is exactly 1 (the division is by the same b - a).
  double t(float value) const {
    double s = value;
    if (log_scale_) s = value > 0.f ? std::log10(s) : -std::numeric_limits<double>::infinity();
    if (degenerate_) return std::isinf(s) ? s : 0.5;
    return (s - a_) / (b_ - a_);  // b_ != a_, both finite; s = +-inf gives +-inf, not NaN
  }

 private:
  bool log_scale_ = false;
  bool degenerate_ = false;
  double a_ = 0, b_ = 1;  // lo and hi, or their log10
};

// A 256-entry table in LINEAR rgb of a ColorMapping over [lo, hi] for the hot render loop:
// built once per frame (256 pow() calls), then lookup() is the t computation and a table read:
// no allocation, a NaN test, branches on the mapping (the same every call) and two compares
// that pick the slot.
//
// Bin i holds the exact colour at the bin's centre t = (i + 0.5) / 256, so the index quantisation
// moves t by at most half a bin, 1/512. Tolerance: every channel of lookup(v) is within
// kTolerance of linear_rgb(v) for every v. Measured by dense sampling, the worst case over the
// shipped maps is 0.0105 (viridis; grey: 0.0044, i.e. 1/512 times the transfer function's
// largest slope, 2.28), so kTolerance = 0.0125 has margin. NaN, below and above values get
// exactly the colours linear_rgb gives them.
class ColorLut {
 public:
  static constexpr int kBins = 256;
  static constexpr float kTolerance = 0.0125f;

  explicit ColorLut(const ColorMapping& mapping);

  Vec3f lookup(float value) const {
    if (std::isnan(value)) return entries_[static_cast<std::size_t>(kNanSlot)];
    if (!categories_.empty()) {
      const bool valid = value >= 0.f && value < static_cast<float>(categories_.size());
      return valid ? categories_[static_cast<std::size_t>(value)] : entries_[static_cast<std::size_t>(kNanSlot)];
    }
    const double t = range_.t(value);
    // Clamped before the conversion (an infinite or huge t would make the cast undefined);
    // t == 1 (value == hi) belongs to the last bin, not to "above".
    const int bin = static_cast<int>(std::min(std::max(t * kBins, 0.0), kBins - 1.0));
    const int slot = t < 0.0 ? kBelowSlot : (t > 1.0 ? kAboveSlot : bin + 1);
    return entries_[static_cast<std::size_t>(slot)];
  }

 private:
  // Layout: below, the kBins bins, above, NaN. Below / above hold the map's end colours when
  // the mapping has no colour for them.
  static constexpr int kBelowSlot = 0, kAboveSlot = kBins + 1, kNanSlot = kBins + 2;

  ColorRange range_;
  std::array<Vec3f, kBins + 3> entries_{};
  std::vector<Vec3f> categories_;  // linear; empty unless the mapping is categorical
};

}  // namespace vicinity
