// OverlapCheck: does the radius look wrong? A radius in the wrong unit (or an estimate fooled by
// the data) makes every sphere overlap dozens or thousands of others: the scene renders as one
// blob, and baking it costs what thousands of neighbours per texel cost. Dense data does not do
// that: touching spheres on a lattice overlap none, a jittered lattice a few, atoms with van der
// Waals radii about 4-8 (bonded neighbours), so the median sphere overlapping more than
// kMaxMedianOverlaps others is reported (`info`, the server's Welcome and REST scene, the viewer).
//
// An estimate, computed once per scene (not at load, which stays a single pass): up to 512
// particles spread evenly over the file order, each against every particle within reach, with
// counts saturating at kOverlapCountCap. Overlaps with spheres more than 4 times the median
// radius are not looked for (a few huge spheres cannot make the median sphere overlap many).
#pragma once

#include <cstdint>
#include <string>

#include "scene/Scene.h"

namespace vicinity {

inline constexpr std::uint32_t kMaxMedianOverlaps = 12;
inline constexpr std::uint32_t kOverlapCountCap = 1000;

struct OverlapEstimate {
  std::uint32_t median = 0;  // other spheres the median sampled sphere overlaps (<= kOverlapCountCap)
  std::uint32_t sampled = 0;
  bool radius_looks_wrong() const { return median > kMaxMedianOverlaps; }
};

// Exact duplicates (scene/Duplicates.h) are left out: they are traced once, and `info` counts them.
OverlapEstimate estimate_overlaps(const Scene& scene);

// The warning to show, or "" when the radius looks plausible.
std::string radius_warning(const OverlapEstimate& estimate);

}  // namespace vicinity
