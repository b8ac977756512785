// Silhouette edges from a depth buffer (the 2004 method and its named future work).
//
// A pixel's edge response is the sum over its neighbours of max(0, depth(centre) - depth(n)):
// the 3x3 Laplacian (8 at the centre, -1 around) restricted to positive differences, so only
// the far side of a discontinuity responds and lines are one pixel wide, not doubled. The 5x5
// kernel (24 at the centre) gives wider support and thicker lines. A background (+inf) centre
// next to a foreground neighbour is a maximal edge; inf - inf never happens (two background
// pixels contribute 0). A pixel is an edge when its response exceeds the threshold.
//
// The threshold is given relative to the scene (in units of the mean particle radius) so one
// setting works across data sets and zoom levels; callers scale it to depth units. Edges need
// only the depth buffer: changing the threshold re-runs this, never the ray tracer.
#pragma once

#include <cstdint>
#include <span>

namespace vicinity {

struct EdgeSettings {
  bool enabled = false;
  float threshold = 2.0f;  // in mean particle radii of depth discontinuity
  bool graded = false;     // intensity grows with the discontinuity: 0 at the threshold, full at 4x it
  int kernel = 3;          // 3 (3x3) or 5 (5x5)
};

// Edge intensity 0..255 per pixel of a width x height depth buffer (row-major, +inf background).
// `threshold` is in depth units. Runs on the calling thread; allocates one row of sums.
void detect_edges(std::span<const float> depth, int width, int height, float threshold, bool graded, int kernel,
                  std::span<std::uint8_t> out);

// Box-filters a (width*factor) x (height*factor) mask down to width x height coverage, so edges
// found on a supersampled depth buffer are anti-aliased like the frame itself.
void downsample_mask(std::span<const std::uint8_t> fine, int width, int height, int factor, std::span<std::uint8_t> out);

}  // namespace vicinity
