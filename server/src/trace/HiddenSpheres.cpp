#include "trace/HiddenSpheres.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vicinity {

namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;
// Caps shrink by this much in cos(angle) before the test, so a configuration covered only up to
// rounding (tangent spheres, a cap that just reaches another) counts as uncovered.
constexpr double kCapMargin = 1e-6;
// Neighbours of a sphere: rings of grid cells around its own, until this many overlapping
// spheres were seen (at most kCapsTested caps of them are tested) or kMaxRing rings.
constexpr std::size_t kEnoughNeighbours = 32;
constexpr std::size_t kCapsFirst = 10;
constexpr int kMaxRing = 2;

// The part {x : dot(x, axis) >= cos_angle} of the unit sphere that another sphere covers.
struct Cap {
  double axis[3];
  double cos_angle;
};

double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Two unit vectors orthogonal to `u` and to each other.
void basis(const double u[3], double e1[3], double e2[3]) {
  const double t[3] = {std::fabs(u[0]) < 0.9 ? 1.0 : 0.0, std::fabs(u[0]) < 0.9 ? 0.0 : 1.0, 0.0};
  e1[0] = u[1] * t[2] - u[2] * t[1], e1[1] = u[2] * t[0] - u[0] * t[2], e1[2] = u[0] * t[1] - u[1] * t[0];
  const double n = std::sqrt(dot(e1, e1));
  for (int a = 0; a < 3; ++a) e1[a] /= n;
  e2[0] = u[1] * e1[2] - u[2] * e1[1], e2[1] = u[2] * e1[0] - u[0] * e1[2], e2[2] = u[0] * e1[1] - u[1] * e1[0];
}

bool in_some_cap(std::span<const Cap> caps, const double x[3]) {
  return std::any_of(caps.begin(), caps.end(), [&](const Cap& c) { return dot(c.axis, x) >= c.cos_angle; });
}

// Is the boundary circle of caps[j] covered by the other caps? Each covers an arc of it.
bool circle_covered(std::span<const Cap> caps, std::size_t j, std::vector<std::pair<double, double>>& arcs) {
  const Cap& cap = caps[j];
  const double h = cap.cos_angle, s = std::sqrt(std::max(0.0, 1 - h * h));
  double e1[3], e2[3];
  basis(cap.axis, e1, e2);
  arcs.clear();
  for (std::size_t k = 0; k < caps.size(); ++k) {
    if (k == j) continue;
    // A point of the circle, h u + s (cos t e1 + sin t e2), is in cap k where
    // a + b cos(t - t0) >= cos_angle_k.
    const double a = h * dot(cap.axis, caps[k].axis);
    const double bx = s * dot(e1, caps[k].axis), by = s * dot(e2, caps[k].axis);
    const double b = std::sqrt(bx * bx + by * by);
    if (a - b >= caps[k].cos_angle) return true;  // the whole circle
    if (a + b < caps[k].cos_angle) continue;      // none of it
    const double t0 = std::atan2(by, bx);
    const double w = std::acos(std::clamp((caps[k].cos_angle - a) / b, -1.0, 1.0));
    double lo = t0 - w, hi = t0 + w;  // within (-2 pi, 2 pi); split at 0 and 2 pi
    if (lo < 0) lo += kTwoPi, hi += kTwoPi;
    if (hi <= kTwoPi) {
      arcs.emplace_back(lo, hi);
    } else {
      arcs.emplace_back(lo, kTwoPi);
      arcs.emplace_back(0.0, hi - kTwoPi);
    }
  }
  std::sort(arcs.begin(), arcs.end());
  double reached = 0;
  for (const auto& [lo, hi] : arcs) {
    if (lo > reached) return false;  // a gap
    reached = std::max(reached, hi);
  }
  return reached >= kTwoPi;
}

// Moves `k` caps spread over the sphere to the front of `caps`: the largest first, then each the
// one farthest from those before it (its axis' largest dot with theirs, plus its own cos, least).
// A few well-spread caps cover a buried sphere where the largest few, all from one side, do not.
void spread_to_front(std::vector<Cap>& caps, std::size_t k, std::vector<double>& closest) {
  k = std::min(k, caps.size());
  closest.assign(caps.size(), -1.0);
  for (std::size_t t = 0; t < k; ++t) {
    std::size_t best = t;
    for (std::size_t i = t + 1; i < caps.size(); ++i)
      if (closest[i] + caps[i].cos_angle < closest[best] + caps[best].cos_angle) best = i;
    std::swap(caps[t], caps[best]);
    std::swap(closest[t], closest[best]);
    for (std::size_t i = t + 1; i < caps.size(); ++i) closest[i] = std::max(closest[i], dot(caps[i].axis, caps[t].axis));
  }
}

// Do these caps cover the sphere? Cheap refutations first: their areas, then directions likely
// to be uncovered (away from their mean axis: a sphere on the union's surface; the axes).
bool caps_cover(std::span<const Cap> caps, std::vector<std::pair<double, double>>& arcs) {
  if (caps.empty()) return false;
  double area = 0;
  for (const Cap& c : caps) area += 1 - c.cos_angle;  // a cap's area over 2 pi
  if (area < 2) return false;
  double away[3] = {0, 0, 0};
  for (const Cap& c : caps)
    for (int a = 0; a < 3; ++a) away[a] -= c.axis[a] * (1 - c.cos_angle);
  const double away_length = std::sqrt(dot(away, away));
  if (away_length > 0) {
    for (double& v : away) v /= away_length;
    if (!in_some_cap(caps, away)) return false;
  }
  for (int a = 0; a < 6; ++a) {
    double x[3] = {0, 0, 0};
    x[a / 2] = a % 2 ? -1.0 : 1.0;
    if (!in_some_cap(caps, x)) return false;
  }
  for (std::size_t j = 0; j < caps.size(); ++j)
    if (!circle_covered(caps, j, arcs)) return false;
  return true;
}

// First kCapsFirst spread caps (enough for almost every buried sphere), then kCapsTested.
bool caps_cover_sphere(std::vector<Cap>& caps, std::vector<std::pair<double, double>>& arcs, std::vector<double>& closest) {
  spread_to_front(caps, kCapsFirst, closest);
  if (caps_cover(std::span(caps).first(std::min(caps.size(), kCapsFirst)), arcs)) return true;
  if (caps.size() <= kCapsFirst) return false;
  spread_to_front(caps, kCapsTested, closest);
  return caps_cover(std::span(caps).first(std::min<std::size_t>(caps.size(), kCapsTested)), arcs);
}

// The cap sphere (o, ro) cuts from sphere (c, r), or false when it cuts none; `contains` is set
// when it holds the whole sphere (with the margin).
bool cap_of(const double c[3], double r, const double o[3], double ro, Cap& cap, bool& contains) {
  const double v[3] = {o[0] - c[0], o[1] - c[1], o[2] - c[2]};
  const double d2 = dot(v, v);
  contains = false;
  if (d2 >= (r + ro) * (r + ro)) return false;  // apart (most candidates of a normal scene)
  const double d = std::sqrt(d2);
  contains = d + r < ro * (1 - kCapMargin);
  if (contains || d == 0 || d >= r + ro || d + ro <= r) return false;
  cap.cos_angle = (r * r + d * d - ro * ro) / (2 * r * d) + kCapMargin;
  if (cap.cos_angle >= 1) return false;
  for (int a = 0; a < 3; ++a) cap.axis[a] = v[a] / d;
  return true;
}

}  // namespace

bool surface_covered(const double c[3], double r, std::span<const double> others) {
  std::vector<Cap> caps;
  for (std::size_t k = 0; k + 4 <= others.size(); k += 4) {
    Cap cap;
    bool contains = false;
    if (cap_of(c, r, &others[k], others[k + 3], cap, contains)) caps.push_back(cap);
    if (contains) return true;
  }
  std::vector<std::pair<double, double>> arcs;
  std::vector<double> closest;
  return caps_cover_sphere(caps, arcs, closest);
}

std::vector<std::uint8_t> find_hidden_spheres(std::span<const float> spheres, std::size_t count) {
  std::vector<std::uint8_t> hidden(count, 0);
  if (count < 2) return hidden;
  const auto centre = [&](std::size_t i, double out[3]) {
    for (int a = 0; a < 3; ++a) out[a] = spheres[4 * i + a];
  };

  // A grid of about two centres a cell, whatever the radii.
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (std::size_t i = 0; i < count; ++i)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], double(spheres[4 * i + a])), hi[a] = std::max(hi[a], double(spheres[4 * i + a]));
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-30});
  double radius_sum = 0;
  for (std::size_t i = 0; i < count; ++i) radius_sum += spheres[4 * i + 3];
  // The centres' volume, each side at least a mean radius (flat or linear data has volume too).
  const double side = std::max(radius_sum / static_cast<double>(count), extent * 1e-3);
  double volume = 1;
  for (int a = 0; a < 3; ++a) volume *= std::max(hi[a] - lo[a], side);
  const double cell = std::max(std::cbrt(2 * volume / static_cast<double>(count)), extent / 1024);
  int dims[3];
  for (int a = 0; a < 3; ++a) dims[a] = std::max(1, static_cast<int>(std::floor((hi[a] - lo[a]) / cell)) + 1);
  const auto cell_index = [&](int x, int y, int z) { return (static_cast<std::size_t>(z) * dims[1] + y) * dims[0] + x; };
  const auto coordinate = [&](double v, int a) { return std::clamp(static_cast<int>((v - lo[a]) / cell), 0, dims[a] - 1); };
  const std::size_t cells = static_cast<std::size_t>(dims[0]) * dims[1] * dims[2];
  std::vector<std::uint32_t> start(cells + 1, 0), items(count);
  std::vector<std::uint32_t> cell_of(count);
  for (std::size_t i = 0; i < count; ++i) {
    double c[3];
    centre(i, c);
    cell_of[i] = static_cast<std::uint32_t>(cell_index(coordinate(c[0], 0), coordinate(c[1], 1), coordinate(c[2], 2)));
    ++start[cell_of[i] + 1];
  }
  for (std::size_t k = 0; k < cells; ++k) start[k + 1] += start[k];
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < count; ++i) items[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }

  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 256), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<Cap> caps;
    std::vector<std::pair<double, double>> arcs;
    std::vector<double> closest;
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      double c[3];
      centre(i, c);
      const double r = spheres[4 * i + 3];
      if (!(r > 0)) continue;
      const int g[3] = {coordinate(c[0], 0), coordinate(c[1], 1), coordinate(c[2], 2)};
      caps.clear();
      bool contained = false;
      std::size_t overlapping = 0;
      for (int ring = 0; ring <= kMaxRing && !contained && overlapping < kEnoughNeighbours; ++ring) {
        for (int z = g[2] - ring; z <= g[2] + ring && !contained; ++z)
          for (int y = g[1] - ring; y <= g[1] + ring && !contained; ++y)
            for (int x = g[0] - ring; x <= g[0] + ring && !contained; ++x) {
              if (std::max({std::abs(x - g[0]), std::abs(y - g[1]), std::abs(z - g[2])}) != ring) continue;  // this ring's shell
              if (x < 0 || y < 0 || z < 0 || x >= dims[0] || y >= dims[1] || z >= dims[2]) continue;
              const std::size_t k = cell_index(x, y, z);
              for (std::uint32_t p = start[k]; p < start[k + 1]; ++p) {
                const std::uint32_t j = items[p];
                if (j == i) continue;
                double o[3];
                centre(j, o);
                const double ro = spheres[4 * j + 3];
                if (o[0] == c[0] && o[1] == c[1] && o[2] == c[2] && ro == r) {  // coincident: the later one is hidden
                  if (j < i) contained = true;
                  continue;
                }
                Cap cap;
                bool contains = false;
                if (cap_of(c, r, o, ro, cap, contains)) caps.push_back(cap), ++overlapping;
                if (contains) contained = true;
              }
            }
      }
      hidden[i] = contained || caps_cover_sphere(caps, arcs, closest);
    }
  });
  return hidden;
}

}  // namespace vicinity
