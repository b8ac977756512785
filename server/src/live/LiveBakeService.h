// LiveBakeService: the server's live bakes (live/LiveBake.h), one per (scene, crop), shared by
// every session looking at that crop, and the one low-priority thread that bakes them.
//
// - A session with AO on whose crop has no baked textures attach()es a LiveView. Attaching is
//   cheap (the service thread calls it): the bake thread builds the crop's BVH (shared through
//   the scene's BvhCache) and the LiveBake when it first works on it.
// - The bake thread works on the viewed, unfinished bake whose views were active last (attach
//   or hint), one step (a batch of particles) at a time, on a TBB arena of low priority at
//   nice 19, so interactive frames keep theirs. A new view of another crop, or the last view of
//   the running bake going, stops the running step within one task of 8 particles; hints only
//   reorder between steps (two views on two crops would otherwise interrupt each other per frame).
// - Memory: every bake is charged LiveBake::memory_estimate() plus its BVH before it is built;
//   unviewed bakes are dropped least recently used first to stay under config.memory_limit.
//   Viewed bakes are kept, so a crop that does not fit beside them, or alone, is refused with a
//   message (its sessions render without AO).
// - A converged bake's TextureSet replaces the live textures at once: the sessions switch to it.
//   Then the saver thread writes it as the CLI's file into the job store's results and records
//   it as a done job (JobStore::begin_adoption / complete_adoption: the job is running while the
//   file is written, so a POST /api/v1/bakes for it answers `existing` throughout). The file is
//   persistence, not convergence: neither the sessions nor the next crop's bake wait for it.
// - notify() is called (any thread; the Server wakes its loop) at most every notify_interval while
//   textures improve, and at once when the visible particles got all their estimates or
//   textures, when a bake converges and when it becomes unavailable.
#pragma once

#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "bake/BakeSettings.h"
#include "catalog/SceneCatalog.h"
#include "jobs/JobStore.h"
#include "live/LiveBake.h"
#include "textures/LoadTextures.h"

namespace vicinity {

struct LiveAoConfig {
  bool enabled = true;
  BakeSettings settings = default_settings();  // what every live bake bakes (its canonical params are announced)
  LiveBakeConfig bake;
  std::size_t memory_limit = std::size_t{2} << 30;  // bytes of live bakes and their BVHs
  std::chrono::milliseconds notify_interval{250};
  int threads = tbb::task_arena::automatic;  // of the low-priority arena
  int texture_tolerance = kDefaultTextureTolerance;  // of the converged TextureSet, as a loaded file's
  TextureStorage texture_storage = kDefaultTextureStorage;  // likewise
  // Unbounded rays only: a crop or step change shows the earlier bake's textures of particles
  // farther than this many radii from what changed as stand-ins until they are baked again, last
  // (live/Reuse.h approximate_reuse; their error by distance: docs/LIVE_AO.md). Unset: off.
  std::optional<double> reuse_beyond;

  // The CLI's defaults with the hidden-particle probe (4 rays per texel): buried particles cost
  // a probe, not a bake.
  static BakeSettings default_settings() {
    BakeSettings s;
    s.hidden_probe = 4;
    return s;
  }
};

// What a session shows about its crop's live bake.
struct LiveStatus {
  enum class State { starting, baking, converged, unavailable };
  State state = State::starting;
  std::string message;  // unavailable: why
  std::uint64_t particles = 0, estimated = 0, full = 0, rays = 0;
  std::uint64_t milestones = 0;  // LiveBake::milestones(): the visible particles' estimates or textures completed
  std::uint64_t reused = 0;  // full textures taken from another crop's bake, or another step's (exact: bounded rays only)
  std::uint64_t provisional = 0;  // textures taken from there as stand-ins (LiveAoConfig::reuse_beyond), baked again
  double seconds = 0;   // since the bake started (to convergence once converged)
  std::string bake_id;  // converged: the bake job it is recorded as
  bool saving = false;  // converged, its file still being written (the job is running until then)
};
const char* to_string(LiveStatus::State state);

class LiveBakeService;

// One session's interest in one live bake; dropping it tells the service (no work for crops
// nobody looks at). Thread-safe.
class LiveView {
 public:
  ~LiveView();
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  // The particles the view's last frame hit and its camera (scene-local frame): reorders the bake.
  void hint(ViewHint hint);
  LiveStatus status() const;
  // The bake whose textures a frame may read (null until it is built, and once it converged or
  // became unavailable); hold it for the frame.
  std::shared_ptr<const LiveBake> bake() const;
  // Once converged: the textures the bake's file loads as (switch to them).
  std::shared_ptr<const SceneTextures> result() const;
  // Increases whenever the textures improved (a step), converged or became unavailable.
  std::uint64_t version() const;
  const std::string& crop_key() const;

 private:
  friend class LiveBakeService;
  struct Entry;
  LiveView(LiveBakeService& service, std::shared_ptr<Entry> entry, std::uint64_t id);
  LiveBakeService& service_;
  std::shared_ptr<Entry> entry_;
  std::uint64_t id_;
};

class LiveBakeService {
 public:
  // `jobs` may be null (no state directory: converged bakes are not recorded). `notify` must be
  // callable from any thread until the service is destroyed. Starts the bake thread.
  LiveBakeService(LiveAoConfig config, JobStore* jobs, std::function<void()> notify);
  // Stops the bake thread (the running step stops within one task). Destroy after every LiveView.
  ~LiveBakeService();
  LiveBakeService(const LiveBakeService&) = delete;
  LiveBakeService& operator=(const LiveBakeService&) = delete;

  // Any thread. The view of (scene, crop) for a camera at `eye` (scene-local frame).
  std::shared_ptr<LiveView> attach(std::shared_ptr<const CatalogScene> scene, const Crop& crop, const std::string& crop_key,
                                   const Vec3d& eye);

  const LiveAoConfig& config() const { return config_; }
  struct Stats {
    std::size_t bakes = 0;         // entries held (built or not)
    std::size_t built = 0;         // of those, with a LiveBake or a converged result in memory
    std::size_t charged_bytes = 0; // what the memory bound counts now
    std::uint64_t evictions = 0;   // bakes dropped for the memory bound
    std::uint64_t steps = 0;       // batches baked
    std::uint64_t estimates = 0, full_textures = 0;  // particles given each, over every bake
  };
  Stats stats() const;
  // Tests: waits until the bake thread has nothing to do (every viewed bake converged or
  // unavailable) and every converged bake is saved, or `timeout` passed; returns whether it is idle.
  bool wait_idle(std::chrono::milliseconds timeout);

 private:
  friend class LiveView;
  using Entry = LiveView::Entry;
  void run();
  void build(const std::shared_ptr<Entry>& entry);
  // Bake thread: takes a done job of the entry's crop and settings as its result; false when
  // there is none (or its file cannot be loaded).
  bool adopt_done(const std::shared_ptr<Entry>& entry, std::size_t particles);
  // Bake thread: the converged bake's TextureSet becomes the entry's result; its file is queued
  // for the saver thread.
  void finish(const std::shared_ptr<Entry>& entry);
  struct PendingSave {  // what the file is made of (LiveBake::write_file), not the live bake
    std::shared_ptr<Entry> entry;
    std::shared_ptr<const RowSpill> rows;
    std::shared_ptr<const SphereBvh> bvh;
    std::string job_id;
  };
  void save_loop();
  void save(const PendingSave& pending);
  void keep_texture_cache(const std::string& job_id, std::size_t particles);
  // Before a new bake's first step: the rows it provably shares with the newest other bake of the
  // scene, or (reuse_beyond) those it takes as stand-ins.
  void reuse(const Entry& entry, LiveBake& bake, const std::vector<std::uint32_t>& selection);
  void detach(Entry& entry, std::uint64_t view);
  void touched(Entry& entry);  // mutex_ held: entry's views were active now
  std::shared_ptr<Entry> pick_locked() const;
  void evict_locked(std::size_t need);
  void notify(bool now);

  LiveAoConfig config_;
  JobStore* jobs_;
  std::function<void()> notify_;
  tbb::task_arena arena_;

  mutable std::mutex mutex_;
  std::condition_variable wake_, idle_;
  bool stopping_ = false;
  bool working_ = false;
  std::map<std::string, std::shared_ptr<Entry>> entries_;
  std::shared_ptr<Entry> running_;
  std::uint64_t tick_ = 0, next_view_ = 1;
  std::size_t charged_ = 0;
  std::uint64_t evictions_ = 0, steps_ = 0, estimates_ = 0, full_textures_ = 0;
  std::atomic<bool> preempt_{false};
  std::chrono::steady_clock::time_point last_notify_{};
  std::deque<PendingSave> saves_;  // oldest first; the one being written stays in front
  bool saver_stopping_ = false;    // the bake thread has stopped: write what is queued, then end
  std::condition_variable save_wake_;
  std::thread saver_;   // writes every pending save before the service is destroyed
  std::thread thread_;  // last: started when everything above exists
};

}  // namespace vicinity
