// Colour maps: names, table interpolation, the sRGB transfer functions, ColorMapping and
// ColorLut. The tables themselves are in ColorMapTables.cpp.
#include "render/ColorMap.h"

#include <cctype>
#include <cstddef>

namespace vicinity {
namespace {

struct NamedMap {
  std::string_view name;
  ColorMapKind kind;
};
constexpr NamedMap kNames[] = {
    {"viridis", ColorMapKind::Viridis}, {"magma", ColorMapKind::Magma},
    {"inferno", ColorMapKind::Inferno}, {"plasma", ColorMapKind::Plasma},
    {"cividis", ColorMapKind::Cividis}, {"coolwarm", ColorMapKind::Coolwarm},
    {"grey", ColorMapKind::Grey},       {"gray", ColorMapKind::Grey},
};

bool equals_ignoring_case(std::string_view a, std::string_view lower) {
  if (a.size() != lower.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != lower[i]) return false;
  return true;
}

// User-supplied colours may hold anything; the renderer must never see NaN or > 1.
float clamp01(float c) { return c > 0.f ? (c < 1.f ? c : 1.f) : 0.f; }  // NaN -> 0
Vec3f clamp01(const Vec3f& c) { return {clamp01(c.x), clamp01(c.y), clamp01(c.z)}; }

// The three colours that do not come from inside the map, shared by linear_rgb and ColorLut so
// the LUT's special slots are exactly what linear_rgb returns.
Vec3f nan_linear(const ColorMapping& m) { return srgb_to_linear(clamp01(m.nan_srgb)); }
Vec3f below_linear(const ColorMapping& m) {
  return srgb_to_linear(m.below_srgb ? clamp01(*m.below_srgb) : colormap_srgb(m.kind, 0.f));
}
Vec3f above_linear(const ColorMapping& m) {
  return srgb_to_linear(m.above_srgb ? clamp01(*m.above_srgb) : colormap_srgb(m.kind, 1.f));
}

}  // namespace

std::optional<ColorMapKind> colormap_from_name(std::string_view name) {
  for (const NamedMap& n : kNames)
    if (equals_ignoring_case(name, n.name)) return n.kind;
  return std::nullopt;
}

std::string_view colormap_name(ColorMapKind kind) {
  switch (kind) {
    case ColorMapKind::Viridis: return "viridis";
    case ColorMapKind::Magma: return "magma";
    case ColorMapKind::Inferno: return "inferno";
    case ColorMapKind::Plasma: return "plasma";
    case ColorMapKind::Cividis: return "cividis";
    case ColorMapKind::Coolwarm: return "coolwarm";
    case ColorMapKind::Grey: return "grey";
  }
  return "unknown";
}

Vec3f colormap_srgb(ColorMapKind kind, float t) {
  t = clamp01(t);
  const std::span<const Vec3f> table = colormap_table(kind);
  if (table.empty()) return {t, t, t};
  const float x = t * static_cast<float>(kColorMapEntries - 1);
  const int i = std::min(static_cast<int>(x), kColorMapEntries - 2);  // t = 1: end of the last segment
  const float f = x - static_cast<float>(i);
  const Vec3f& a = table[static_cast<std::size_t>(i)];
  const Vec3f& b = table[static_cast<std::size_t>(i) + 1];
  // std::lerp is exact at f = 0 and 1 (the published entries come back bit for bit) and stays
  // within [a, b], so the result never leaves [0, 1].
  return {std::lerp(a.x, b.x, f), std::lerp(a.y, b.y, f), std::lerp(a.z, b.z, f)};
}

float srgb_to_linear(float c) {
  const double x = c;
  return static_cast<float>(x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4));
}

float linear_to_srgb(float c) {
  const double x = c;
  return static_cast<float>(x <= 0.0031308 ? x * 12.92 : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055);
}

Vec3f srgb_to_linear(const Vec3f& c) { return {srgb_to_linear(c.x), srgb_to_linear(c.y), srgb_to_linear(c.z)}; }
Vec3f linear_to_srgb(const Vec3f& c) { return {linear_to_srgb(c.x), linear_to_srgb(c.y), linear_to_srgb(c.z)}; }

ColorRange::ColorRange(const ColorMapping& mapping) : log_scale_(mapping.log_scale) {
  double a = mapping.lo, b = mapping.hi;
  bool usable = std::isfinite(a) && std::isfinite(b);
  if (usable && log_scale_) {
    if (a > 0 && b > 0) {
      a = std::log10(a);
      b = std::log10(b);
    } else if (b > 0) {
      b = std::log10(b);
      a = b - ColorMapping::kLogFallbackDecades;
    } else if (a > 0) {
      a = std::log10(a);
      b = a - ColorMapping::kLogFallbackDecades;
    } else {
      usable = false;  // no positive bound: nothing to take a logarithm of
    }
  }
  // Distinct floats have distinct logarithms in double, so a == b only for lo == hi.
  degenerate_ = !usable || a == b;
  if (!degenerate_) {
    a_ = a;
    b_ = b;
  }
}

Vec3f ColorMapping::linear_rgb(float value) const {
  if (std::isnan(value)) return nan_linear(*this);
  if (!category_srgb.empty()) {
    if (!(value >= 0.f && value < static_cast<float>(category_srgb.size()))) return nan_linear(*this);
    return srgb_to_linear(category_srgb[static_cast<std::size_t>(value)]);
  }
  const double t = ColorRange(*this).t(value);
  if (t < 0.0) return below_linear(*this);
  if (t > 1.0) return above_linear(*this);
  return srgb_to_linear(colormap_srgb(kind, static_cast<float>(t)));
}

ColorLut::ColorLut(const ColorMapping& mapping) : range_(mapping) {
  entries_[kBelowSlot] = below_linear(mapping);
  for (int i = 0; i < kBins; ++i) {
    const float t = (static_cast<float>(i) + 0.5f) / kBins;  // the bin's centre
    entries_[static_cast<std::size_t>(i) + 1] = srgb_to_linear(colormap_srgb(mapping.kind, t));
  }
  entries_[kAboveSlot] = above_linear(mapping);
  entries_[kNanSlot] = nan_linear(mapping);
  categories_.reserve(mapping.category_srgb.size());
  for (const Vec3f& c : mapping.category_srgb) categories_.push_back(srgb_to_linear(c));
}

}  // namespace vicinity
