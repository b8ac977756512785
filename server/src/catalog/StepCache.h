// StepCache: a served series of timesteps (scene/Series.h) as CatalogScenes, one per step, with
// the id "<series id>@<step index>". Steps are loaded on demand on loader threads of their own
// (the service thread never parses), prefetched ahead of the step a viewer shows, and shared:
// every session, REST request and bake job that asks for step k while anyone holds it gets the
// same CatalogScene (and so the same crop BVHs and live bakes).
//
// Memory bound: the cache keeps recently used steps, each charged its Scene's memory and the BVH
// it warmed, least recently used first out, within `memory_limit` bytes. A step some session or
// job still holds stays alive beyond that (it is shown, so it is needed) and is found again by a
// weak reference; so resident steps cost at most memory_limit plus the steps being shown and
// baked, one per session and job at most, plus the loads in flight (one per loader thread).
//
// Threads: every member may be called from any thread. Loads run on `loader_threads` threads
// (nice 10, each building its BVHs alone: they use what the renders leave idle);
// the on_ready callback is called from a loader thread after every load, successful or not; the
// Server makes it wake its loop.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "catalog/SceneCatalog.h"
#include "scene/Series.h"

namespace vicinity {

struct StepCacheConfig {
  std::size_t memory_limit = std::size_t{1} << 30;  // bytes of steps kept beyond those in use
  int prefetch = 2;        // steps ahead of a shown one, in the direction of travel
  int loader_threads = default_loader_threads();  // at least 1

  // A step parses on one thread (and builds its BVH there): loads scale by loading several
  // steps at once, a quarter of the cores, at least 2 and at most 16.
  static int default_loader_threads();
  bool follow = false;     // refresh() is polled by the server (serve --follow)
  std::size_t initial_step = 0;  // what the series' bare id stands for (serve --step / --timestep)
};

class StepCache {
 public:
  struct Stats {
    std::size_t cached = 0;         // steps the cache keeps (strong references)
    std::size_t cached_bytes = 0;   // what they are charged
    std::size_t limit = 0;
    std::uint64_t loads = 0;        // steps parsed since start
    std::uint64_t hits = 0;         // try_get/get answered from memory
    std::uint64_t misses = 0;       // ... that had to wait for a load
    std::uint64_t prefetch_hits = 0;  // hits on a step loaded by a prefetch before anyone asked for it
    std::uint64_t evictions = 0;
    std::uint64_t failures = 0;     // steps that did not load
  };

  // `initial_crop`: the crop a step's sessions start with (and whose BVH a load warms when no
  // other crop is asked for).
  StepCache(std::string series_id, std::shared_ptr<SceneSeries> series, Crop initial_crop, LoadOptions load_options,
            EmbreeDevice& device, StepCacheConfig config);
  ~StepCache();  // stops the loaders (a load in progress finishes first)
  StepCache(const StepCache&) = delete;
  StepCache& operator=(const StepCache&) = delete;

  // Called from a loader thread after each load (or failure); the Server wakes its loop with it
  // and clears it before it goes.
  void set_on_ready(std::function<void()> on_ready);

  const std::string& id() const { return id_; }
  const SceneSeries& series() const { return *series_; }
  std::size_t size() const { return series_->size(); }
  const StepCacheConfig& config() const { return config_; }
  const Crop& initial_crop() const { return initial_crop_; }
  std::size_t initial_step() const { return config_.initial_step; }
  static std::string step_id(const std::string& series_id, std::size_t step);
  // "<series>@<k>" -> (series, k); nullopt when `id` does not have that form.
  static std::optional<std::pair<std::string, std::size_t>> parse_step_id(const std::string& id);

  // Step k if it is in memory (cached or held by anyone); else nullptr, and its load is queued
  // ahead of every prefetch. A step that failed to load answers nullptr and failure(k) says why.
  std::shared_ptr<const CatalogScene> try_get(std::size_t k);
  // Step k, loaded on the calling thread if no one has it (REST workers, bake jobs). Throws
  // InputError naming the file and line when it does not load, or for k beyond the series.
  std::shared_ptr<const CatalogScene> get(std::size_t k);
  // Why step k did not load (the loader's message, naming the file and line); nullopt if it did
  // or was never tried.
  std::optional<std::string> failure(std::size_t k) const;
  // Queue loads of `steps` (k beyond the series are skipped) behind every demanded load,
  // dropping older prefetches; each load also builds the BVH of `crop` and keeps it with the step.
  void prefetch(const std::vector<std::size_t>& steps, const Crop& crop);
  // The steps to prefetch after showing `shown`, coming from `previous`: `config.prefetch` steps
  // in the direction of travel, wrapping past the end (a looping play).
  std::vector<std::size_t> prefetch_after(std::size_t shown, std::optional<std::size_t> previous) const;
  // Whether step k is in memory now (tests, benchmarks).
  bool resident(std::size_t k) const;

  // Follow: picks up steps appended to the series (SceneSeries::refresh()). When the source was
  // re-indexed, steps in memory are dropped from the cache (their indices may mean other steps
  // now; sessions keep what they show).
  RefreshResult refresh();

  Stats stats() const;

 private:
  struct Entry {
    std::weak_ptr<const CatalogScene> scene;    // while anyone holds it
    std::shared_ptr<const CatalogScene> kept;   // while the cache keeps it (LRU)
    std::shared_ptr<const SphereBvh> warm;      // the BVH the load built, kept with `kept`
    std::size_t bytes = 0;
    bool prefetched = false;                    // loaded ahead of demand, not asked for since
    std::list<std::size_t>::iterator lru;       // valid while kept
  };
  struct Loaded {
    std::shared_ptr<const CatalogScene> scene;
    std::shared_ptr<const SphereBvh> warm;
  };

  Loaded load(std::size_t k, const Crop& crop) const;  // no lock held
  void loader();                                         // a loader thread
  // mutex_ held:
  std::shared_ptr<const CatalogScene> find_locked(std::size_t k);  // counts a hit
  void keep_locked(std::size_t k, Loaded loaded, bool prefetched);
  void touch_locked(Entry& entry, std::size_t k);
  void evict_locked();

  const std::string id_;
  const std::shared_ptr<SceneSeries> series_;
  const Crop initial_crop_;
  const LoadOptions load_options_;
  EmbreeDevice& device_;
  const StepCacheConfig config_;

  mutable std::mutex mutex_;
  std::condition_variable work_;
  bool stopping_ = false;
  std::function<void()> on_ready_;
  std::uint64_t generation_ = 0;             // bumped when the series is re-indexed
  std::map<std::size_t, Entry> entries_;
  std::list<std::size_t> lru_;               // kept steps, most recently used first
  std::size_t kept_bytes_ = 0;
  std::deque<std::size_t> demanded_;         // newest demand first
  std::deque<std::size_t> prefetches_;       // in order
  Crop prefetch_crop_;
  std::map<std::size_t, bool> loading_;      // step -> whether a demand waits for it
  std::map<std::size_t, std::string> failures_;
  Stats stats_;
  std::vector<std::thread> loaders_;
};

}  // namespace vicinity
