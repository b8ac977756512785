// Summary statistics of a scene's radii, attributes and overlaps (for `vicinity info`, and for the colour
// map ranges a client is offered). NaN and Inf values are counted, not folded into min/max.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "scene/OverlapCheck.h"
#include "scene/Scene.h"

namespace vicinity {

struct ValueStats {
  double min = 0, max = 0, mean = 0;  // over finite values; all 0 when there are none
  std::uint64_t finite = 0, nan = 0, inf = 0;
};

ValueStats compute_stats(std::span<const float> values);

struct SceneStats {
  ValueStats radius;
  std::vector<std::pair<std::string, ValueStats>> attributes;
  OverlapEstimate overlaps;  // whether the radius looks wrong (scene/OverlapCheck.h)
};

SceneStats compute_stats(const Scene& scene);

}  // namespace vicinity
