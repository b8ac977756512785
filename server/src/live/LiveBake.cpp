#include "live/LiveBake.h"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>
#include <limits>
#include <numeric>

#include "bake/BakeToFile.h"
#include "base/Check.h"
#include "base/InputError.h"
#include "textures/TextureFile.h"

namespace vicinity {

namespace {

// The largest luminance an escaping ray adds: the live textures' 8-bit range.
float background_bound(const Background& b) { return b.sky ? std::max({b.top, b.bottom, 0.f}) : std::max(b.uniform, 0.f); }

void atomic_max(std::atomic<std::uint32_t>& bits, float value) {
  if (!(value > 0.f)) return;
  std::uint32_t seen = bits.load(std::memory_order_relaxed);
  while (std::bit_cast<std::uint32_t>(value) > seen && !bits.compare_exchange_weak(seen, std::bit_cast<std::uint32_t>(value))) {
  }
}

}  // namespace

struct LiveBake::Scratch {
  struct Rows {
    std::vector<float> ao, estimate;
    std::vector<std::uint8_t> inside;
  };
  tbb::enumerable_thread_specific<Rows> local;
};

LiveBake::LiveBake(std::shared_ptr<const SphereBvh> bvh, Crop crop, BakeSettings settings, LiveBakeConfig config)
    : bvh_(std::move(bvh)), crop_(std::move(crop)), settings_(std::move(settings)), config_(std::move(config)),
      texels_(static_cast<std::size_t>(settings_.resolution) * settings_.resolution), scheduler_(*bvh_, settings_),
      textures_(bvh_->size(), settings_.resolution, config_.estimate_resolution, settings_.gamma, background_bound(settings_.background)),
      scratch_(std::make_unique<Scratch>()) {
  if (settings_.light) throw InputError("live bake: baked light is not supported live (bake it as a job)");
  rows_ = std::make_shared<RowSpill>(bvh_->size(), texels_, config_.spill_dir);
}

LiveBake::~LiveBake() = default;

std::size_t LiveBake::memory_estimate(std::size_t particles, const BakeSettings& settings, const LiveBakeConfig& config) {
  // Textures, the order (8 B an item, at most two items a particle) and the sphere grid (about
  // 12 B a particle: a cell index per particle and a few cells per particle).
  return LiveTextures::bytes_for(particles, settings.resolution, config.estimate_resolution) + particles * (2 * sizeof(Item) + 12);
}

std::size_t LiveBake::memory_bytes() const {
  return textures_.memory_bytes() + order_.capacity() * sizeof(Item) + scheduler_.grid_bytes();
}

void LiveBake::hint(std::uint64_t view, ViewHint hint) {
  std::lock_guard lock(hints_mutex_);
  ++hints_serial_;
  for (auto& [id, h] : hints_)
    if (id == view) {
      h = std::move(hint);
      return;
    }
  hints_.emplace_back(view, std::move(hint));
}

void LiveBake::forget_view(std::uint64_t view) {
  std::lock_guard lock(hints_mutex_);
  std::erase_if(hints_, [&](const auto& h) { return h.first == view; });
  ++hints_serial_;
}

void LiveBake::rebuild_order() {
  std::vector<std::pair<std::uint64_t, ViewHint>> hints;
  {
    std::lock_guard lock(hints_mutex_);
    hints = hints_;
    order_serial_ = hints_serial_;
  }
  const std::size_t n = bvh_->size();
  // Pixels per primitive over every view's last frame.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> visible;
  for (const auto& [id, h] : hints) visible.insert(visible.end(), h.visible.begin(), h.visible.end());
  std::sort(visible.begin(), visible.end());
  std::size_t merged = 0;
  for (std::size_t k = 0; k < visible.size(); ++k) {
    if (visible[k].first >= n) continue;  // a hint for another BVH of the same key cannot happen; be safe
    if (merged > 0 && visible[merged - 1].first == visible[k].first) visible[merged - 1].second += visible[k].second;
    else visible[merged++] = visible[k];
  }
  visible.resize(merged);
  std::stable_sort(visible.begin(), visible.end(), [](const auto& a, const auto& b) { return a.second > b.second; });

  // The rest by distance to the nearest camera (squared, in the BVH's frame); without a camera, in order.
  std::vector<std::uint32_t> rest(n);
  std::iota(rest.begin(), rest.end(), 0u);
  if (!hints.empty()) {
    std::vector<float> distance(n);
    for (std::uint32_t p = 0; p < n; ++p) {
      const Vec3d c(bvh_->centre(p));
      double best = std::numeric_limits<double>::infinity();
      for (const auto& [id, h] : hints) best = std::min(best, dot(c - h.eye, c - h.eye));
      distance[p] = static_cast<float>(best);
    }
    std::stable_sort(rest.begin(), rest.end(), [&](std::uint32_t a, std::uint32_t b) { return distance[a] < distance[b]; });
  }

  order_.clear();
  order_.reserve(visible.empty() ? 2 * n : n + visible.size());
  const auto needs = [&](std::uint32_t p, Pass pass) {
    const LiveTextures::Level level = textures_.level(p);
    return pass == Pass::estimate ? level == LiveTextures::Level::none : level != LiveTextures::Level::full;
  };
  if (visible.empty()) {
    for (const std::uint32_t p : rest)
      if (needs(p, Pass::estimate)) order_.push_back({p, Pass::estimate, false});
  } else {
    for (const auto& [p, pixels] : visible)
      if (needs(p, Pass::estimate)) order_.push_back({p, Pass::estimate, true});
    for (const auto& [p, pixels] : visible)
      if (needs(p, Pass::full)) order_.push_back({p, Pass::full, true});
  }
  std::vector<std::uint8_t> queued(n, 0);
  for (const auto& [p, pixels] : visible) queued[p] = 1;
  for (const std::uint32_t p : rest)
    if (!queued[p] && needs(p, Pass::full)) order_.push_back({p, Pass::full, false});
  cursor_ = 0;
}

bool LiveBake::step(const std::atomic<bool>* stop) {
  if (converged()) return false;
  {
    std::lock_guard lock(hints_mutex_);
    if (hints_serial_ != order_serial_) order_serial_ = ~0ull;
  }
  if (order_serial_ == ~0ull || cursor_ >= order_.size()) rebuild_order();
  batch_.clear();
  const std::size_t batch_start = cursor_;
  Pass pass = Pass::estimate;
  bool seen = false;
  while (cursor_ < order_.size()) {
    const Item item = order_[cursor_];
    if (!batch_.empty() && (item.pass != pass || item.seen != seen)) break;
    pass = item.pass;
    seen = item.seen;
    if (batch_.size() >= (pass == Pass::estimate ? config_.estimate_batch : config_.full_batch)) break;
    ++cursor_;
    const LiveTextures::Level level = textures_.level(item.prim);
    if (pass == Pass::estimate ? level == LiveTextures::Level::none : level != LiveTextures::Level::full) batch_.push_back(item.prim);
  }
  if (batch_.empty()) return !converged();
  const std::size_t estimate_texels = static_cast<std::size_t>(config_.estimate_resolution) * config_.estimate_resolution;
  const bool finished = scheduler_.run(batch_.size(), [&](ParticleBaker& baker, std::size_t k) {
    const std::uint32_t prim = batch_[k];
    Scratch::Rows& rows = scratch_->local.local();
    if (pass == Pass::estimate) {
      rows.estimate.resize(estimate_texels);
      baker.estimate(prim, config_.estimate_resolution, config_.estimate_rays, rows.estimate);
      textures_.publish_estimate(prim, rows.estimate);
      estimated_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    rows.ao.resize(texels_);
    rows.inside.resize(texels_);
    std::uint64_t inside_count = 0;
    if (!baker.bake(prim, ParticleRows{rows.ao, rows.inside, {}}, inside_count))
      progress_.hidden_particles.fetch_add(1, std::memory_order_relaxed);
    rows_->write(prim, rows.ao, rows.inside);
    for (const float v : rows.ao) atomic_max(ao_max_bits_, v);
    const bool had_texture = textures_.level(prim) != LiveTextures::Level::none;
    textures_.publish_full(prim, rows.ao);
    if (!had_texture) estimated_.fetch_add(1, std::memory_order_relaxed);
    full_.fetch_add(1, std::memory_order_release);
  }, progress_, stop);
  if (!finished) {
    cursor_ = batch_start;  // the batch's rest was skipped: the next step starts it again
  } else if (seen && (cursor_ == order_.size() || order_[cursor_].pass != pass || !order_[cursor_].seen)) {
    milestones_.fetch_add(1, std::memory_order_relaxed);
  }
  return !converged();
}

std::size_t LiveBake::take_rows(const RowSpill& donor, std::span<const ReusePair> pairs) {
  std::vector<float> ao(texels_);
  std::vector<std::uint8_t> inside(texels_);
  std::size_t taken = 0;
  for (const ReusePair& pair : pairs) {
    if (!donor.has(pair.donor) || textures_.level(pair.target) == LiveTextures::Level::full) continue;
    donor.read(pair.donor, ao, inside);
    rows_->write(pair.target, ao, inside);
    for (const float v : ao) atomic_max(ao_max_bits_, v);
    if (textures_.level(pair.target) == LiveTextures::Level::none) estimated_.fetch_add(1, std::memory_order_relaxed);
    textures_.publish_full(pair.target, ao);
    full_.fetch_add(1, std::memory_order_release);
    ++taken;
  }
  reused_ += taken;
  return taken;
}

void LiveBake::write_file(const std::string& path) const {
  VICINITY_CHECK(converged());
  TextureFileWriter writer(path, bake_file_info(*bvh_, crop_, settings_));
  rows_->read_all([&](std::span<const float> ao, std::span<const std::uint8_t> inside) { writer.append(ao, inside); });
  writer.commit();
}

TextureSet LiveBake::build_texture_set(int tolerance) const {
  VICINITY_CHECK(converged());
  const float ao_max = std::bit_cast<float>(ao_max_bits_.load());
  TextureSet::Builder builder(settings_.resolution, bvh_->size(), settings_.gamma, ao_max, tolerance);
  rows_->read_all([&](std::span<const float> ao, std::span<const std::uint8_t>) { builder.add_rows(ao); });
  return std::move(builder).finish();
}

}  // namespace vicinity
