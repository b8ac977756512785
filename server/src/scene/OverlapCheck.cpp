#include "scene/OverlapCheck.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <vector>

namespace vicinity {

namespace {

constexpr std::uint32_t kSamples = 512;
constexpr std::size_t kBucketCap = 4 * kOverlapCountCap;  // particles kept per cell; more saturate the count anyway

struct CellIndex {
  float origin[3];
  float inv_cell;
  int cell(const Vec3f& p, int axis) const { return static_cast<int>(std::floor((p[axis] - origin[axis]) * inv_cell)); }
};

std::uint64_t key_of(int x, int y, int z) {
  const auto part = [](int v) { return static_cast<std::uint64_t>(static_cast<std::uint32_t>(v) & 0x1FFFFFu); };
  return part(x) | part(y) << 21 | part(z) << 42;
}

// Open addressing from a cell's key to its bucket; the cells are only those some sample looks in.
class CellBuckets {
 public:
  explicit CellBuckets(std::size_t cells) : keys_(std::bit_ceil(2 * cells + 2), kEmpty), bucket_of_(keys_.size()) {}
  // The bucket of `key`, made when `create`; -1 when absent.
  std::int64_t find(std::uint64_t key, bool create) {
    const std::size_t mask = keys_.size() - 1;
    for (std::size_t slot = (key * 0x9e3779b97f4a7c15ull) >> 20 & mask;; slot = (slot + 1) & mask) {
      if (keys_[slot] == key) return static_cast<std::int64_t>(bucket_of_[slot]);
      if (keys_[slot] != kEmpty) continue;
      if (!create) return -1;
      keys_[slot] = key;
      bucket_of_[slot] = buckets.size();
      buckets.emplace_back();
      return static_cast<std::int64_t>(bucket_of_[slot]);
    }
  }
  std::vector<std::vector<std::uint32_t>> buckets;

 private:
  static constexpr std::uint64_t kEmpty = ~0ull;
  std::vector<std::uint64_t> keys_;
  std::vector<std::size_t> bucket_of_;
};

}  // namespace

OverlapEstimate estimate_overlaps(const Scene& scene) {
  OverlapEstimate estimate;
  const std::size_t n = scene.size();
  if (n < 2) return estimate;
  const std::span<const std::uint32_t> duplicates = scene.duplicates();
  const auto is_duplicate = [&](std::size_t i) { return std::binary_search(duplicates.begin(), duplicates.end(), i); };
  std::vector<std::uint32_t> samples;
  const std::uint32_t wanted = static_cast<std::uint32_t>(std::min<std::size_t>(n, kSamples));
  for (std::uint32_t k = 0; k < wanted; ++k) {
    const auto i = static_cast<std::uint32_t>(static_cast<std::uint64_t>(k) * n / wanted);
    if (!is_duplicate(i)) samples.push_back(i);
  }
  if (samples.empty()) return estimate;
  std::vector<float> sample_radii;
  for (std::uint32_t i : samples) sample_radii.push_back(scene.radius(i));
  std::nth_element(sample_radii.begin(), sample_radii.begin() + sample_radii.size() / 2, sample_radii.end());
  const float median_radius = sample_radii[sample_radii.size() / 2];
  float largest = scene.global_radius();
  if (scene.has_per_particle_radius()) largest = *std::max_element(scene.radii().begin(), scene.radii().end());
  const float reach_radius = std::min(largest, 4.f * median_radius);  // the largest neighbour looked for

  const Bounds3f bounds = scene.local_bounds();
  const float extent = std::max({bounds.hi.x - bounds.lo.x, bounds.hi.y - bounds.lo.y, bounds.hi.z - bounds.lo.z, 1e-30f});
  // Cells of about a diameter, but never more than 2^20 per axis (the key holds 21 bits).
  const float cell = std::max({2.f * median_radius, extent * 1e-6f, reach_radius});
  const CellIndex index{{bounds.lo.x, bounds.lo.y, bounds.lo.z}, 1.f / cell};

  // The cells each sample looks in: its centre +- (its radius + reach_radius).
  const auto for_each_cell_of = [&](std::uint32_t i, auto&& f) {
    const Vec3f c = scene.local_position(i);
    // A huge sample sphere is not the median one: bounding its reach bounds the cells it visits.
    const float reach = std::min(scene.radius(i), 4.f * median_radius) + reach_radius;
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = index.cell(c - Vec3f(reach, reach, reach), a);
      hi[a] = index.cell(c + Vec3f(reach, reach, reach), a);
    }
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) f(key_of(x, y, z));
  };
  std::size_t looked_in = 0;
  for (std::uint32_t i : samples) for_each_cell_of(i, [&](std::uint64_t) { ++looked_in; });
  CellBuckets cells(looked_in);
  for (std::uint32_t i : samples) for_each_cell_of(i, [&](std::uint64_t key) { cells.find(key, true); });
  // One pass over the particles: each goes to its cell's bucket, if a sample looks there.
  for (std::size_t j = 0; j < n; ++j) {
    const Vec3f c = scene.local_position(j);
    const std::int64_t b = cells.find(key_of(index.cell(c, 0), index.cell(c, 1), index.cell(c, 2)), false);
    if (b < 0) continue;
    std::vector<std::uint32_t>& bucket = cells.buckets[static_cast<std::size_t>(b)];
    if (bucket.size() < kBucketCap && !is_duplicate(j)) bucket.push_back(static_cast<std::uint32_t>(j));
  }
  std::vector<std::uint32_t> counts;
  counts.reserve(samples.size());
  for (std::uint32_t i : samples) {
    const Vec3f c = scene.local_position(i);
    const float r = scene.radius(i);
    std::uint32_t count = 0;
    for_each_cell_of(i, [&](std::uint64_t key) {
      if (count >= kOverlapCountCap) return;
      for (std::uint32_t j : cells.buckets[static_cast<std::size_t>(cells.find(key, false))]) {
        if (j == i) continue;
        const Vec3f d = scene.local_position(j) - c;
        const float limit = r + scene.radius(j);
        if (dot(d, d) < limit * limit && ++count >= kOverlapCountCap) return;
      }
    });
    counts.push_back(count);
  }
  std::nth_element(counts.begin(), counts.begin() + counts.size() / 2, counts.end());
  estimate.median = counts[counts.size() / 2];
  estimate.sampled = static_cast<std::uint32_t>(samples.size());
  return estimate;
}

std::string radius_warning(const OverlapEstimate& estimate) {
  if (!estimate.radius_looks_wrong()) return "";
  const std::string count = estimate.median >= kOverlapCountCap ? "at least " + std::to_string(kOverlapCountCap)
                                                                 : std::to_string(estimate.median);
  return "the radius looks wrong: the median sphere overlaps " + count + " others (more than " +
         std::to_string(kMaxMedianOverlaps) + "); the scene will look like one blob (check --radius and its unit)";
}

}  // namespace vicinity
