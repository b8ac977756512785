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
// Neighbours of a sphere: rings of grid cells around its own, until this many caps were cut
// (at most kCapsTested of them are tested) or kMaxRing rings.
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

// Moves caps spread over the sphere to positions [first, last) of `caps`: the largest first, then
// each the one farthest from those before it (its axis' largest dot with theirs, plus its own cos,
// least). A few well-spread caps cover a buried sphere where the largest few, all from one side,
// do not. `closest` carries the dots from one call to the next, which continues the same order.
void spread_to_front(std::vector<Cap>& caps, std::size_t first, std::size_t last, std::vector<double>& closest) {
  last = std::min(last, caps.size());
  if (first == 0) closest.assign(caps.size(), -1.0);
  for (std::size_t t = first; t < last; ++t) {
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
  spread_to_front(caps, 0, kCapsFirst, closest);
  if (caps_cover(std::span(caps).first(std::min(caps.size(), kCapsFirst)), arcs)) return true;
  if (caps.size() <= kCapsFirst) return false;
  spread_to_front(caps, kCapsFirst, kCapsTested, closest);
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

// Sphere centres in a uniform grid of about two a cell, whatever the radii (a sphere overlapping
// thousands of others looks at a few rings of cells round its own, not at all of them).
class DensityGrid {
 public:
  DensityGrid(std::span<const float> spheres, std::size_t count) {
    double radius_sum = 0;
    for (std::size_t i = 0; i < count; ++i) {
      for (int a = 0; a < 3; ++a) lo_[a] = std::min(lo_[a], double(spheres[4 * i + a])), hi_[a] = std::max(hi_[a], double(spheres[4 * i + a]));
      radius_sum += spheres[4 * i + 3];
    }
    const double extent = std::max({hi_[0] - lo_[0], hi_[1] - lo_[1], hi_[2] - lo_[2], 1e-30});
    // The centres' volume, each side at least a mean radius (flat or linear data has volume too).
    const double side = std::max(radius_sum / static_cast<double>(count), extent * 1e-3);
    double volume = 1;
    for (int a = 0; a < 3; ++a) volume *= std::max(hi_[a] - lo_[a], side);
    cell_ = std::max(std::cbrt(2 * volume / static_cast<double>(count)), extent / 1024);
    for (int a = 0; a < 3; ++a) dims_[a] = std::max(1, static_cast<int>(std::floor((hi_[a] - lo_[a]) / cell_)) + 1);
    // Counting sort of the spheres by cell.
    start_.assign(static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2] + 1, 0);
    items_.resize(count);
    std::vector<std::uint32_t> cell_of(count);
    for (std::size_t i = 0; i < count; ++i) {
      const double c[3] = {spheres[4 * i], spheres[4 * i + 1], spheres[4 * i + 2]};
      cell_of[i] = static_cast<std::uint32_t>(index(coordinate(c[0], 0), coordinate(c[1], 1), coordinate(c[2], 2)));
      ++start_[cell_of[i] + 1];
    }
    for (std::size_t k = 0; k + 1 < start_.size(); ++k) start_[k + 1] += start_[k];
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < count; ++i) items_[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }

  // Calls visit(sphere) for the spheres of the cells exactly `ring` cells from the one holding
  // `point` (ring 0: that cell), until visit returns false.
  template <typename Visit>
  void for_each_in_ring(const double point[3], int ring, Visit&& visit) const {
    const int g[3] = {coordinate(point[0], 0), coordinate(point[1], 1), coordinate(point[2], 2)};
    for (int z = std::max(0, g[2] - ring); z <= std::min(dims_[2] - 1, g[2] + ring); ++z)
      for (int y = std::max(0, g[1] - ring); y <= std::min(dims_[1] - 1, g[1] + ring); ++y)
        for (int x = std::max(0, g[0] - ring); x <= std::min(dims_[0] - 1, g[0] + ring); ++x) {
          if (std::max({std::abs(x - g[0]), std::abs(y - g[1]), std::abs(z - g[2])}) != ring) continue;  // inside the ring
          const std::size_t k = index(x, y, z);
          for (std::uint32_t p = start_[k]; p < start_[k + 1]; ++p)
            if (!visit(items_[p])) return;
        }
  }

 private:
  std::size_t index(int x, int y, int z) const { return (static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x; }
  int coordinate(double v, int a) const { return std::clamp(static_cast<int>((v - lo_[a]) / cell_), 0, dims_[a] - 1); }

  double lo_[3] = {INFINITY, INFINITY, INFINITY}, hi_[3] = {-INFINITY, -INFINITY, -INFINITY};
  double cell_ = 1;
  int dims_[3] = {1, 1, 1};
  std::vector<std::uint32_t> start_, items_;  // the spheres of cell k: items_[start_[k] .. start_[k + 1])
};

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
  const DensityGrid grid(spheres, count);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 256), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<Cap> caps;
    std::vector<std::pair<double, double>> arcs;
    std::vector<double> closest;
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const double c[3] = {spheres[4 * i], spheres[4 * i + 1], spheres[4 * i + 2]};
      const double r = spheres[4 * i + 3];
      if (!(r > 0)) continue;
      caps.clear();
      bool contained = false;
      for (int ring = 0; ring <= kMaxRing && !contained && caps.size() < kEnoughNeighbours; ++ring)
        grid.for_each_in_ring(c, ring, [&](std::uint32_t j) {
          if (j == i) return true;
          const double o[3] = {spheres[4 * j], spheres[4 * j + 1], spheres[4 * j + 2]};
          const double ro = spheres[4 * j + 3];
          if (o[0] == c[0] && o[1] == c[1] && o[2] == c[2] && ro == r) {  // coincident: the later one is hidden
            contained = j < i;
            return !contained;
          }
          Cap cap;
          if (cap_of(c, r, o, ro, cap, contained)) caps.push_back(cap);
          return !contained;
        });
      hidden[i] = contained || caps_cover_sphere(caps, arcs, closest);
    }
  });
  return hidden;
}

}  // namespace vicinity
