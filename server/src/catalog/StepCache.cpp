#include "catalog/StepCache.h"

#include <sys/resource.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>

#include "base/InputError.h"
#include "scene/SceneHash.h"

namespace vicinity {

int StepCacheConfig::default_loader_threads() {
  return std::clamp(static_cast<int>(std::thread::hardware_concurrency()) / 4, 2, 16);
}

std::string StepCache::step_id(const std::string& series_id, std::size_t step) {
  return series_id + "@" + std::to_string(step);
}

std::optional<std::pair<std::string, std::size_t>> StepCache::parse_step_id(const std::string& id) {
  const std::size_t at = id.rfind('@');
  if (at == std::string::npos || at == 0 || at + 1 == id.size()) return std::nullopt;
  std::size_t k = 0;
  const char* end = id.data() + id.size();
  const auto [ptr, ec] = std::from_chars(id.data() + at + 1, end, k);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return std::pair{id.substr(0, at), k};
}

StepCache::StepCache(std::string series_id, std::shared_ptr<SceneSeries> series, Crop initial_crop, LoadOptions load_options,
                     EmbreeDevice& device, StepCacheConfig config)
    : id_(std::move(series_id)), series_(std::move(series)), initial_crop_(std::move(initial_crop)),
      load_options_(std::move(load_options)), device_(device), config_(config), prefetch_crop_(initial_crop_) {
  stats_.limit = config_.memory_limit;
  for (int i = 0; i < std::max(1, config_.loader_threads); ++i) loaders_.emplace_back([this] { loader(); });
}

void StepCache::set_on_ready(std::function<void()> on_ready) {
  const std::lock_guard lock(mutex_);
  on_ready_ = std::move(on_ready);
}

StepCache::~StepCache() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  work_.notify_all();
  for (std::thread& t : loaders_) t.join();
}

StepCache::Loaded StepCache::load(std::size_t k, const Crop& crop) const {
  LoadedStep step = series_->load_step(k);
  auto scene = std::make_shared<CatalogScene>(step_id(id_, k), step.file, std::move(step.scene), initial_crop_, device_);
  scene->load_options = load_options_;
  scene->step = SeriesStep{id_, k, step.info};
  Loaded loaded;
  // The crop the viewers look at now: their first frame of this step needs no BVH build. A crop
  // this step refuses (a label it does not have) is the session's to report, not a failed load.
  try {
    loaded.warm = scene->bvhs.get(crop, describe(crop));
  } catch (const InputError&) {
  }
  loaded.scene = std::move(scene);
  return loaded;
}

std::shared_ptr<const CatalogScene> StepCache::find_locked(std::size_t k) {
  const auto it = entries_.find(k);
  if (it == entries_.end()) return nullptr;
  std::shared_ptr<const CatalogScene> scene = it->second.scene.lock();
  if (!scene) return nullptr;
  ++stats_.hits;
  if (it->second.prefetched) ++stats_.prefetch_hits;
  it->second.prefetched = false;
  if (it->second.kept) touch_locked(it->second, k);
  return scene;
}

void StepCache::touch_locked(Entry& entry, std::size_t k) {
  lru_.erase(entry.lru);
  lru_.push_front(k);
  entry.lru = lru_.begin();
}

void StepCache::keep_locked(std::size_t k, Loaded loaded, bool prefetched) {
  Entry& entry = entries_[k];
  if (entry.kept) {  // loaded twice (get() beside a loader): keep the first
    touch_locked(entry, k);
    return;
  }
  if (const auto held = entry.scene.lock()) loaded.scene = held;  // someone holds an evicted copy: share it
  entry.bytes = loaded.scene->scene.memory_bytes();
  if (loaded.warm) entry.bytes += static_cast<std::size_t>(std::max<std::int64_t>(0, loaded.warm->stats().bvh_bytes)) +
                                  loaded.warm->stats().buffer_bytes;
  entry.scene = loaded.scene;
  entry.kept = std::move(loaded.scene);
  entry.warm = std::move(loaded.warm);
  entry.prefetched = prefetched;
  lru_.push_front(k);
  entry.lru = lru_.begin();
  kept_bytes_ += entry.bytes;
  evict_locked();
}

void StepCache::evict_locked() {
  // The newest step stays even when it alone is over the limit: it was just asked for.
  while (kept_bytes_ > config_.memory_limit && lru_.size() > 1) {
    const std::size_t k = lru_.back();
    lru_.pop_back();
    Entry& entry = entries_[k];
    kept_bytes_ -= entry.bytes;
    entry.kept.reset();
    entry.warm.reset();
    entry.prefetched = false;
    ++stats_.evictions;
  }
  // Entries nobody holds any more are forgotten.
  for (auto it = entries_.begin(); it != entries_.end();)
    it = !it->second.kept && it->second.scene.expired() ? entries_.erase(it) : std::next(it);
}

std::shared_ptr<const CatalogScene> StepCache::try_get(std::size_t k) {
  std::unique_lock lock(mutex_);
  if (auto scene = find_locked(k)) return scene;
  if (failures_.count(k) || k >= series_->size()) return nullptr;
  const auto loading = loading_.find(k);
  if (loading != loading_.end()) {
    if (!loading->second) ++stats_.misses;  // a prefetch in progress: now someone waits for it
    loading->second = true;
    return nullptr;
  }
  ++stats_.misses;
  std::erase(demanded_, k);
  demanded_.push_front(k);
  lock.unlock();
  work_.notify_one();
  return nullptr;
}

std::shared_ptr<const CatalogScene> StepCache::get(std::size_t k) {
  {
    const std::lock_guard lock(mutex_);
    if (auto scene = find_locked(k)) return scene;
    ++stats_.misses;
  }
  if (k >= series_->size())
    throw InputError(InputLocation{series_->source(), std::nullopt, std::nullopt, "step"},
                     "no step " + std::to_string(k) + ": " + steps_of(*series_));
  std::uint64_t generation = 0;
  {
    const std::lock_guard lock(mutex_);
    generation = generation_;
  }
  Loaded loaded = load(k, initial_crop_);  // throws InputError (file, line)
  const std::lock_guard lock(mutex_);
  ++stats_.loads;
  if (generation != generation_) return loaded.scene;  // re-indexed meanwhile: not cached
  keep_locked(k, loaded, false);
  return entries_[k].scene.lock();
}

std::optional<std::string> StepCache::failure(std::size_t k) const {
  const std::lock_guard lock(mutex_);
  const auto it = failures_.find(k);
  if (it == failures_.end()) return std::nullopt;
  return it->second;
}

void StepCache::prefetch(const std::vector<std::size_t>& steps, const Crop& crop) {
  {
    const std::lock_guard lock(mutex_);
    prefetches_.clear();
    prefetch_crop_ = crop;
    for (const std::size_t k : steps) {
      if (k >= series_->size() || failures_.count(k) || loading_.count(k)) continue;
      if (const auto it = entries_.find(k); it != entries_.end() && !it->second.scene.expired()) continue;
      prefetches_.push_back(k);
    }
  }
  work_.notify_all();
}

std::vector<std::size_t> StepCache::prefetch_after(std::size_t shown, std::optional<std::size_t> previous) const {
  const std::size_t n = series_->size();
  std::vector<std::size_t> steps;
  if (n < 2) return steps;
  const bool backwards = previous && *previous > shown && !(*previous == n - 1 && shown == 0);
  for (int i = 1; i <= config_.prefetch && static_cast<std::size_t>(i) < n; ++i)
    steps.push_back(backwards ? (shown + n - static_cast<std::size_t>(i) % n) % n : (shown + static_cast<std::size_t>(i)) % n);
  return steps;
}

bool StepCache::resident(std::size_t k) const {
  const std::lock_guard lock(mutex_);
  const auto it = entries_.find(k);
  return it != entries_.end() && !it->second.scene.expired();
}

void StepCache::loader() {
  // Loads run beside the renders of the steps shown (a prefetch while the current step renders):
  // at a lower OS priority, and in an arena of this thread alone (an Embree build would otherwise
  // spread over the render workers' TBB threads), they take the cores the renders leave idle. A
  // demanded load has the machine to itself anyway: its session waits for it. (Raising a thread's
  // nice value needs no privilege.)
  setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 10);
  tbb::task_arena arena(1);
  std::unique_lock lock(mutex_);
  while (true) {
    work_.wait(lock, [&] { return stopping_ || !demanded_.empty() || !prefetches_.empty(); });
    if (stopping_) return;
    const bool demanded = !demanded_.empty();
    std::deque<std::size_t>& queue = demanded ? demanded_ : prefetches_;
    const std::size_t k = queue.front();
    queue.pop_front();
    if (loading_.count(k) || failures_.count(k)) continue;
    if (const auto it = entries_.find(k); it != entries_.end() && !it->second.scene.expired()) continue;
    loading_[k] = demanded;
    const Crop crop = prefetch_crop_;
    const std::uint64_t generation = generation_;
    lock.unlock();
    std::optional<Loaded> loaded;
    std::string error;
    try {
      arena.execute([&] { loaded = load(k, crop); });
    } catch (const std::exception& e) {  // InputError (file, line), or out of memory: this step only
      error = e.what();
    }
    lock.lock();
    const bool waited = loading_[k];
    loading_.erase(k);
    if (generation != generation_) {
      // Re-indexed meanwhile: step k may be another step now. Whoever waits asks again.
    } else if (loaded) {
      ++stats_.loads;
      keep_locked(k, std::move(*loaded), !waited);
    } else {
      ++stats_.failures;
      failures_[k] = error;
    }
    if (on_ready_) {
      const std::function<void()> ready = on_ready_;
      lock.unlock();
      ready();
      lock.lock();
    }
  }
}

RefreshResult StepCache::refresh() {
  RefreshResult result = series_->refresh();
  if (result.reindexed) {
    const std::lock_guard lock(mutex_);
    ++generation_;
    lru_.clear();
    entries_.clear();
    kept_bytes_ = 0;
    failures_.clear();
    demanded_.clear();
    prefetches_.clear();
  } else if (result.added > 0) {
    const std::lock_guard lock(mutex_);
    failures_.clear();  // a step past the old end that failed may be complete now
  }
  return result;
}

StepCache::Stats StepCache::stats() const {
  const std::lock_guard lock(mutex_);
  Stats s = stats_;
  s.cached = lru_.size();
  s.cached_bytes = kept_bytes_;
  return s;
}

}  // namespace vicinity
