// Colours for categorical attributes, one per label: CPK colours (Jmol's table, what molecular
// viewers show) for an attribute named "element", with a qualitative palette (Tableau 10,
// matplotlib's "tab10", cycled) for elements Jmol has no colour for and for every other
// categorical attribute (residue names, chains, atom names). sRGB in [0, 1].
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "math/Vec3.h"
#include "scene/Scene.h"

namespace vicinity {

std::vector<Vec3f> categorical_colors_srgb(const Attribute& attribute);
// The CPK colour of an element symbol ("C", "cl"), if Jmol's table has it.
std::optional<Vec3f> cpk_color_srgb(std::string_view element);
// 0xRRGGBB of an sRGB colour (as the viewer's legend receives it).
std::uint32_t packed_rgb(const Vec3f& srgb);

}  // namespace vicinity
