#include "live/LiveBake.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <limits>

#include "bake/BakeToFile.h"
#include "base/Check.h"
#include "base/InputError.h"
#include "textures/Bilinear.h"
#include "textures/TexelMask.h"
#include "textures/TextureFile.h"
#include "trace/MortonOrder.h"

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
    std::vector<std::uint64_t> mask;
  };
  tbb::enumerable_thread_specific<Rows> local;
};

LiveBake::LiveBake(std::shared_ptr<const SphereBvh> bvh, Crop crop, BakeSettings settings, LiveBakeConfig config)
    : bvh_(std::move(bvh)), crop_(std::move(crop)), settings_(std::move(settings)), config_(std::move(config)),
      texels_(static_cast<std::size_t>(settings_.resolution) * settings_.resolution), scheduler_(*bvh_, settings_),
      textures_(bvh_->size(), settings_.resolution, config_.estimate_resolution, settings_.gamma, background_bound(settings_.background)),
      scratch_(std::make_unique<Scratch>()), probe_passed_(std::make_unique<std::uint8_t[]>(bvh_->size())) {
  if (settings_.light) throw InputError("live bake: baked light is not supported live (bake it as a job)");
  rows_ = std::make_shared<RowSpill>(bvh_->size(), texels_, config_.spill_dir);
  morton_ = morton_order(*bvh_);
}

LiveBake::~LiveBake() = default;

std::size_t LiveBake::memory_estimate(std::size_t particles, const BakeSettings& settings, const LiveBakeConfig& config) {
  // Textures, the order (at most two items a particle, three for a visible one), the probe and
  // stand-in flags, the Morton order and the sphere grid (about 12 B a particle: a cell index per
  // particle and a few cells per particle). The texels pass's masks are per visible particle (a
  // view's pixels at most).
  return LiveTextures::bytes_for(particles, settings.resolution, config.estimate_resolution) +
         particles * (2 * sizeof(Item) + 2 + sizeof(std::uint32_t) + 12);
}

std::size_t LiveBake::memory_bytes() const {
  return textures_.memory_bytes() + order_.capacity() * sizeof(Item) + bvh_->size() + morton_.size() * sizeof(std::uint32_t) +
         scheduler_.grid_bytes() + wanted_.capacity() * sizeof(std::uint64_t) + provisional_.capacity();
}

void LiveBake::hint(std::uint64_t view, ViewHint hint) {
  std::lock_guard lock(hints_mutex_);
  for (auto& [id, h] : hints_)
    if (id == view) {
      // A resting view sends the same hint with every frame, and what it still needs only
      // shrinks as texels become final: the order stands (no re-sort). Unless the older hint
      // came from a frame without live textures, which could not say which texels it needs.
      if (h.eye == hint.eye && h.visible == hint.visible && (h.with_demand || !hint.with_demand)) return;
      h = std::move(hint);
      ++hints_serial_;
      if (reorder_due()) reorder_.store(true, std::memory_order_relaxed);
      return;
    }
  hints_.emplace_back(view, std::move(hint));
  ++hints_serial_;
  if (reorder_due()) reorder_.store(true, std::memory_order_relaxed);
}

bool LiveBake::reorder_due() const {
  return std::chrono::steady_clock::now().time_since_epoch().count() >= reorder_due_ns_.load(std::memory_order_relaxed);
}

void LiveBake::forget_view(std::uint64_t view) {
  std::lock_guard lock(hints_mutex_);
  std::erase_if(hints_, [&](const auto& h) { return h.first == view; });
  ++hints_serial_;
  if (reorder_due()) reorder_.store(true, std::memory_order_relaxed);
}

void LiveBake::rebuild_order() {
  const auto started = std::chrono::steady_clock::now();
  std::vector<std::pair<std::uint64_t, ViewHint>> hints;
  {
    std::lock_guard lock(hints_mutex_);
    hints = hints_;
    order_serial_ = hints_serial_;
    reorder_.store(false, std::memory_order_relaxed);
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

  // The rest nearest the cameras first, in chunks of particles next to each other in space:
  // kRestChunk consecutive in Morton order, the chunks by their particle nearest to a camera
  // (squared distance, in the BVH's frame); without a camera, in Morton order. A plain distance
  // order spreads every batch over a spherical shell, and its rays then miss the caches.
  std::vector<std::uint32_t> rest;
  if (hints.empty()) {
    rest = morton_;
  } else {
    const std::size_t chunks = (n + kRestChunk - 1) / kRestChunk;
    std::vector<std::pair<float, std::uint32_t>> nearest(chunks);
    for (std::size_t c = 0; c < chunks; ++c) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t k = c * kRestChunk; k < std::min(n, (c + 1) * kRestChunk); ++k) {
        const Vec3d centre(bvh_->centre(morton_[k]));
        for (const auto& [id, h] : hints) best = std::min(best, dot(centre - h.eye, centre - h.eye));
      }
      nearest[c] = {static_cast<float>(best), static_cast<std::uint32_t>(c)};
    }
    std::sort(nearest.begin(), nearest.end());
    rest.reserve(n);
    for (const auto& [distance, c] : nearest)
      rest.insert(rest.end(), morton_.begin() + static_cast<std::ptrdiff_t>(c * kRestChunk),
                  morton_.begin() + static_cast<std::ptrdiff_t>(std::min(n, (c + 1) * kRestChunk)));
  }

  // The texels each visible particle's samples read and found not final, as masks.
  // A pixel's other samples may show a particle no first sample hit: it joins the visible ones.
  const std::size_t words = texel_mask::words(settings_.resolution);
  visible_index_.assign(n, ~0u);
  for (std::size_t k = 0; k < visible.size(); ++k) visible_index_[visible[k].first] = static_cast<std::uint32_t>(k);
  wanted_.assign(visible.size() * words, 0);
  for (const auto& [id, h] : hints)
    for (const TexelDemand& d : h.demand) {
      if (d.primitive >= n || d.texel >= texels_) continue;
      if (visible_index_[d.primitive] == ~0u) {
        visible_index_[d.primitive] = static_cast<std::uint32_t>(visible.size());
        visible.emplace_back(d.primitive, 0);
        wanted_.resize(wanted_.size() + words, 0);
      }
      const std::span<std::uint64_t> mask(wanted_.data() + visible_index_[d.primitive] * words, words);
      for (const int t : bilinear::footprint_texels(settings_.resolution, static_cast<int>(d.texel)).texels) texel_mask::set(mask, t);
    }

  order_.clear();
  order_.reserve(visible.empty() ? 2 * n : n + 2 * visible.size());
  const auto add = [&](std::uint32_t p, Pass pass, bool seen, std::uint32_t wanted = 0) {
    if (const Item item{p, pass, seen, wanted}; needs(item)) order_.push_back(item);
  };
  if (visible.empty()) {
    for (const std::uint32_t p : rest) add(p, Pass::estimate, false);
  } else {
    for (const auto& [p, pixels] : visible)
      if (pixels > 0) add(p, Pass::estimate, true);  // not those only other samples showed: their texels come next
    for (std::size_t k = 0; k < visible.size(); ++k) {
      const std::span<const std::uint64_t> mask(wanted_.data() + k * words, words);
      if (std::any_of(mask.begin(), mask.end(), [](std::uint64_t w) { return w != 0; }))
        add(visible[k].first, Pass::texels, true, static_cast<std::uint32_t>(k));
    }
    for (const auto& [p, pixels] : visible) add(p, Pass::full, true);
  }
  std::vector<std::uint8_t> queued(n, 0);
  for (const auto& [p, pixels] : visible) queued[p] = 1;
  const auto stand_in = [&](std::uint32_t p) { return !provisional_.empty() && provisional_[p] != 0; };
  for (const std::uint32_t p : rest)
    if (!queued[p] && !stand_in(p)) add(p, Pass::full, false);
  if (!provisional_.empty())  // their stand-ins are close already: refined last
    for (const std::uint32_t p : rest)
      if (!queued[p] && stand_in(p)) add(p, Pass::full, false);
  cursor_ = 0;
  const auto now = std::chrono::steady_clock::now();
  const auto wait = std::max<std::chrono::steady_clock::duration>(config_.reorder_interval, 4 * (now - started));
  reorder_due_ns_.store((now + wait).time_since_epoch().count(), std::memory_order_relaxed);
}

bool LiveBake::needs(const Item& item) const {
  const LiveTextures::Level level = textures_.level(item.prim);
  switch (item.pass) {
    case Pass::estimate:
      return level == LiveTextures::Level::none;
    case Pass::texels: {
      if (level == LiveTextures::Level::full) return false;
      const std::size_t words = texel_mask::words(settings_.resolution);
      const std::uint64_t* const wanted = wanted_.data() + item.wanted * words;
      if (level != LiveTextures::Level::partial) return true;
      const std::span<const std::uint64_t> exact = textures_.exact_texels(item.prim);
      for (std::size_t w = 0; w < words; ++w)
        if (wanted[w] & ~exact[w]) return true;
      return false;
    }
    case Pass::full:
      return level != LiveTextures::Level::full;
  }
  return false;
}

bool LiveBake::step(const std::atomic<bool>* stop) {
  if (converged()) return false;
  {
    std::lock_guard lock(hints_mutex_);
    // A changed hint rebuilds the order once a rebuild is due; until then the batch runs on.
    if (hints_serial_ != order_serial_ && (order_serial_ == ~0ull || reorder_due())) order_serial_ = ~0ull;
    else reorder_.store(false, std::memory_order_relaxed);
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
    const std::size_t limit = pass == Pass::estimate ? config_.estimate_batch : pass == Pass::texels ? config_.texels_batch : config_.full_batch;
    if (batch_.size() >= limit) break;
    ++cursor_;
    if (needs(item)) batch_.push_back(item);
  }
  if (batch_.empty()) return !converged();
  const bool finished = scheduler_.run(batch_.size(), [&](ParticleBaker& baker, std::size_t k) {
    const Item& item = batch_[k];
    switch (item.pass) {
      case Pass::estimate: return bake_estimate(baker, item.prim);
      case Pass::texels: return bake_wanted(baker, item);
      case Pass::full: return bake_full(baker, item.prim);
    }
  }, progress_, stop, &reorder_);
  if (!finished) {
    cursor_ = batch_start;  // the batch's rest was skipped: the next step starts it again
  } else if (seen && (cursor_ == order_.size() || order_[cursor_].pass != pass || !order_[cursor_].seen)) {
    milestones_.fetch_add(1, std::memory_order_relaxed);
  }
  return !converged();
}

void LiveBake::bake_estimate(ParticleBaker& baker, std::uint32_t prim) {
  Scratch::Rows& rows = scratch_->local.local();
  rows.estimate.resize(static_cast<std::size_t>(config_.estimate_resolution) * config_.estimate_resolution);
  baker.estimate(prim, config_.estimate_resolution, config_.estimate_rays, rows.estimate);
  textures_.publish_estimate(prim, rows.estimate);
  estimated_.fetch_add(1, std::memory_order_relaxed);
}

void LiveBake::bake_wanted(ParticleBaker& baker, const Item& item) {
  const std::uint32_t prim = item.prim;
  Scratch::Rows& rows = scratch_->local.local();
  rows.ao.resize(texels_);
  rows.inside.resize(texels_);
  const std::size_t words = texel_mask::words(settings_.resolution);
  rows.mask.assign(wanted_.begin() + static_cast<std::ptrdiff_t>(item.wanted * words),
                   wanted_.begin() + static_cast<std::ptrdiff_t>((item.wanted + 1) * words));
  const LiveTextures::Level level = textures_.level(prim);
  if (level == LiveTextures::Level::partial) {
    const std::span<const std::uint64_t> exact = textures_.exact_texels(prim);
    for (std::size_t w = 0; w < words; ++w) rows.mask[w] &= ~exact[w];
    rows_->read(prim, rows.ao, rows.inside);  // the texels earlier passes baked
  }
  bool visible = probe_passed_[prim] != 0;
  std::uint64_t inside_count = 0;
  const ParticleBaker::Texels baked = baker.bake_texels(prim, rows.mask, visible, ParticleRows{rows.ao, rows.inside, {}}, inside_count);
  if (baker.interrupted()) return;  // a later step bakes it again
  if (baked == ParticleBaker::Texels::whole) {
    publish_full(prim, rows.ao, rows.inside, settings_.hidden_probe > 0 && !visible);
    return;
  }
  probe_passed_[prim] = visible;
  rows_->write(prim, rows.ao, rows.inside, false);
  if (level == LiveTextures::Level::none) estimated_.fetch_add(1, std::memory_order_relaxed);
  textures_.publish_partial(prim, rows.ao, rows.mask);
}

void LiveBake::bake_full(ParticleBaker& baker, std::uint32_t prim) {
  Scratch::Rows& rows = scratch_->local.local();
  rows.ao.resize(texels_);
  rows.inside.resize(texels_);
  std::uint64_t inside_count = 0;
  const ParticleRows out{rows.ao, rows.inside, {}};
  bool visible = true;
  const std::span<const std::uint64_t> exact = textures_.exact_texels(prim);
  if (textures_.level(prim) == LiveTextures::Level::partial && std::any_of(exact.begin(), exact.end(), [](std::uint64_t w) { return w != 0; })) {
    // Only the texels the texels pass left; its probe verdict stands.
    rows_->read(prim, rows.ao, rows.inside);
    rows.mask.assign(exact.begin(), exact.end());
    visible = probe_passed_[prim] != 0;
    baker.bake_rest(prim, rows.mask, visible, out, inside_count);
  } else {
    visible = baker.bake(prim, out, inside_count);  // from nothing, or from a stand-in (no exact texel)
  }
  if (baker.interrupted()) return;  // a later step bakes it again
  publish_full(prim, rows.ao, rows.inside, settings_.hidden_probe > 0 && !visible);
}

void LiveBake::publish_full(std::uint32_t prim, std::span<const float> ao, std::span<const std::uint8_t> inside, bool hidden) {
  if (hidden) progress_.hidden_particles.fetch_add(1, std::memory_order_relaxed);
  rows_->write(prim, ao, inside);
  for (const float v : ao) atomic_max(ao_max_bits_, v);
  if (textures_.level(prim) == LiveTextures::Level::none) estimated_.fetch_add(1, std::memory_order_relaxed);
  textures_.publish_full(prim, ao);
  full_.fetch_add(1, std::memory_order_release);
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

std::size_t LiveBake::take_provisional_rows(const RowSpill& donor, std::span<const ReusePair> pairs) {
  if (pairs.empty()) return 0;
  if (provisional_.empty()) provisional_.assign(bvh_->size(), 0);
  // In parallel (on the caller's arena): a row is a read, a write and 256 encoded texels, and a
  // half-space cut of 10^6 particles takes hundreds of thousands before the first step.
  std::atomic<std::size_t> taken{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pairs.size(), 256), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<float> ao(texels_);
    std::vector<std::uint8_t> inside(texels_);
    std::size_t here = 0;
    for (std::size_t k = range.begin(); k < range.end(); ++k) {
      const ReusePair& pair = pairs[k];
      if (!donor.has(pair.donor) || textures_.level(pair.target) != LiveTextures::Level::none) continue;
      donor.read(pair.donor, ao, inside);
      // A partial row: the texels pass reads it back and overwrites what it bakes; not the
      // file's (only complete rows are), and not its ao_max.
      rows_->write(pair.target, ao, inside, false);
      textures_.publish_provisional(pair.target, ao);
      provisional_[pair.target] = 1;
      ++here;
    }
    taken.fetch_add(here, std::memory_order_relaxed);
  });
  estimated_.fetch_add(taken, std::memory_order_relaxed);
  provisional_count_ += taken;
  return taken;
}

void LiveBake::write_file(const std::string& path) const {
  VICINITY_CHECK(converged());
  write_file(*rows_, *bvh_, crop_, settings_, path);
}

void LiveBake::write_file(const RowSpill& rows, const SphereBvh& bvh, const Crop& crop, const BakeSettings& settings, const std::string& path) {
  TextureFileWriter writer(path, bake_file_info(bvh, crop, settings));
  rows.read_all([&](std::span<const float> ao, std::span<const std::uint8_t> inside) { writer.append(ao, inside); });
  writer.commit();
}

TextureSet LiveBake::build_texture_set(int tolerance, TextureStorage storage) const {
  VICINITY_CHECK(converged());
  const float ao_max = std::bit_cast<float>(ao_max_bits_.load());
  TextureSet::Builder builder(settings_.resolution, bvh_->size(), settings_.gamma, ao_max, tolerance, storage);
  builder.set_bake_samples(settings_.samples);
  rows_->read_all([&](std::span<const float> ao, std::span<const std::uint8_t>) { builder.add_rows(ao); });
  return std::move(builder).finish();
}

}  // namespace vicinity
