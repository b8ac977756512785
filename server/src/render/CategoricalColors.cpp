#include "render/CategoricalColors.h"

#include <algorithm>
#include <cmath>

namespace vicinity {

namespace {

struct ElementColor {
  const char* symbol;
  std::uint32_t rgb;
};

// Jmol's CPK colours (jmol.sourceforge.net/jscolors), for the elements MD files hold most.
constexpr ElementColor kCpk[] = {
    {"H", 0xFFFFFF},  {"He", 0xD9FFFF}, {"Li", 0xCC80FF}, {"Be", 0xC2FF00}, {"B", 0xFFB5B5},  {"C", 0x909090},
    {"N", 0x3050F8},  {"O", 0xFF0D0D},  {"F", 0x90E050},  {"Ne", 0xB3E3F5}, {"Na", 0xAB5CF2}, {"Mg", 0x8AFF00},
    {"Al", 0xBFA6A6}, {"Si", 0xF0C8A0}, {"P", 0xFF8000},  {"S", 0xFFFF30},  {"Cl", 0x1FF01F}, {"Ar", 0x80D1E3},
    {"K", 0x8F40D4},  {"Ca", 0x3DFF00}, {"Ti", 0xBFC2C7}, {"Cr", 0x8A99C7}, {"Mn", 0x9C7AC7}, {"Fe", 0xE06633},
    {"Co", 0xF090A0}, {"Ni", 0x50D050}, {"Cu", 0xC88033}, {"Zn", 0x7D80B0}, {"Se", 0xFFA100}, {"Br", 0xA62929},
    {"Ag", 0xC0C0C0}, {"I", 0x940094},  {"Xe", 0x429EB0}, {"Pt", 0xD0D0E0}, {"Au", 0xFFD123}, {"Hg", 0xB8B8D0},
    {"Pb", 0x575961}, {"U", 0x008FFF},
};

// Tableau 10 (matplotlib's tab10).
constexpr std::uint32_t kQualitative[] = {0x1F77B4, 0xFF7F0E, 0x2CA02C, 0xD62728, 0x9467BD,
                                          0x8C564B, 0xE377C2, 0x7F7F7F, 0xBCBD22, 0x17BECF};

Vec3f unpack(std::uint32_t rgb) {
  return {static_cast<float>((rgb >> 16) & 0xFF) / 255.f, static_cast<float>((rgb >> 8) & 0xFF) / 255.f,
          static_cast<float>(rgb & 0xFF) / 255.f};
}

bool same_symbol(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if ((a[i] | 0x20) != (b[i] | 0x20)) return false;
  return true;
}

}  // namespace

std::optional<Vec3f> cpk_color_srgb(std::string_view element) {
  for (const ElementColor& e : kCpk)
    if (same_symbol(element, e.symbol)) return unpack(e.rgb);
  return std::nullopt;
}

std::vector<Vec3f> categorical_colors_srgb(const Attribute& attribute) {
  std::vector<Vec3f> colors;
  colors.reserve(attribute.labels.size());
  const bool elements = attribute.name == "element";
  std::size_t next = 0;  // the palette entry for the next label without a CPK colour
  for (const std::string& label : attribute.labels) {
    const std::optional<Vec3f> cpk = elements ? cpk_color_srgb(label) : std::nullopt;
    colors.push_back(cpk ? *cpk : unpack(kQualitative[next++ % std::size(kQualitative)]));
  }
  return colors;
}

std::uint32_t packed_rgb(const Vec3f& srgb) {
  const auto channel = [](float c) {
    return static_cast<std::uint32_t>(std::lround(std::clamp(c, 0.f, 1.f) * 255.f));
  };
  return channel(srgb.x) << 16 | channel(srgb.y) << 8 | channel(srgb.z);
}

}  // namespace vicinity
