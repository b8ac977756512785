#include "live/LiveBakeService.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>

#include "base/InputError.h"
#include "textures/LoadTextures.h"

namespace vicinity {

using Clock = std::chrono::steady_clock;

const char* to_string(LiveStatus::State state) {
  switch (state) {
    case LiveStatus::State::starting: return "starting";
    case LiveStatus::State::baking: return "baking";
    case LiveStatus::State::converged: return "converged";
    case LiveStatus::State::unavailable: return "unavailable";
  }
  return "unknown";
}

// One (scene, crop): the fields after `crop_key` are the service's, under its mutex.
struct LiveView::Entry {
  std::string key;
  std::shared_ptr<const CatalogScene> scene;
  Crop crop;
  std::string crop_key;

  std::shared_ptr<LiveBake> bake;                 // built by the bake thread; dropped once converged
  std::shared_ptr<const SceneTextures> result;    // converged
  std::string bake_id;                            // the job it is recorded as
  bool saving = false;                            // its file is queued or being written
  std::string save_error;                         // why it was not saved
  std::string unavailable;                        // why this crop gets no live AO
  std::map<std::uint64_t, ViewHint> pending;      // hints that came before the bake was built
  std::size_t views = 0;
  std::uint64_t last_active = 0;
  std::size_t charged = 0;                        // bytes counted against the memory limit
  std::uint64_t particles = 0, rays = 0, reused = 0, provisional = 0;
  // What a later crop's bake may take rows from (live/Reuse.h), kept past convergence: the
  // float rows on disk and the scene index of each primitive.
  std::shared_ptr<const RowSpill> rows;
  std::shared_ptr<const std::vector<std::uint32_t>> selection;
  Clock::time_point started{};
  double seconds = 0;
  std::atomic<std::uint64_t> version{0};
};

// ---- LiveView ----

LiveView::LiveView(LiveBakeService& service, std::shared_ptr<Entry> entry, std::uint64_t id)
    : service_(service), entry_(std::move(entry)), id_(id) {}

LiveView::~LiveView() { service_.detach(*entry_, id_); }

void LiveView::hint(ViewHint hint) {
  std::lock_guard lock(service_.mutex_);
  service_.touched(*entry_);
  if (entry_->bake) entry_->bake->hint(id_, std::move(hint));
  else if (!entry_->result && entry_->unavailable.empty()) entry_->pending[id_] = std::move(hint);
  service_.wake_.notify_one();
}

LiveStatus LiveView::status() const {
  std::lock_guard lock(service_.mutex_);
  const Entry& e = *entry_;
  LiveStatus s;
  s.particles = e.particles;
  s.bake_id = e.bake_id;
  s.reused = e.reused;
  s.provisional = e.provisional;
  if (!e.unavailable.empty()) {
    s.state = LiveStatus::State::unavailable;
    s.message = e.unavailable;
  } else if (e.result) {
    s.state = LiveStatus::State::converged;
    s.estimated = s.full = e.particles;
    s.rays = e.rays;
    s.seconds = e.seconds;
    s.saving = e.saving;
    s.message = e.saving ? "saving as bake " + e.bake_id.substr(0, 8) + "…" : e.save_error;
  } else if (e.bake) {
    s.state = LiveStatus::State::baking;
    s.estimated = e.bake->estimated();
    s.full = e.bake->full();
    s.rays = e.bake->rays();
    s.milestones = e.bake->milestones();
    s.seconds = std::chrono::duration<double>(Clock::now() - e.started).count();
  }
  return s;
}

std::shared_ptr<const LiveBake> LiveView::bake() const {
  std::lock_guard lock(service_.mutex_);
  return entry_->bake;
}

std::shared_ptr<const SceneTextures> LiveView::result() const {
  std::lock_guard lock(service_.mutex_);
  return entry_->result;
}

std::uint64_t LiveView::version() const { return entry_->version.load(std::memory_order_acquire); }
const std::string& LiveView::crop_key() const { return entry_->crop_key; }

// ---- LiveBakeService ----

LiveBakeService::LiveBakeService(LiveAoConfig config, JobStore* jobs, std::function<void()> notify)
    : config_(std::move(config)), jobs_(jobs), notify_(std::move(notify)), arena_(config_.threads, 1, tbb::task_arena::priority::low) {
  if (const std::string problem = config_.settings.validate(); !problem.empty()) throw InputError("live ao: " + problem);
  if (config_.settings.light) throw InputError("live ao: baked light is not supported live");
  saver_ = std::thread([this] { save_loop(); });
  thread_ = std::thread([this] { run(); });
}

LiveBakeService::~LiveBakeService() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    preempt_.store(true);
  }
  wake_.notify_all();
  thread_.join();  // no save is queued after this
  {
    std::lock_guard lock(mutex_);
    saver_stopping_ = true;
  }
  save_wake_.notify_all();
  saver_.join();
}

std::shared_ptr<LiveView> LiveBakeService::attach(std::shared_ptr<const CatalogScene> scene, const Crop& crop,
                                                  const std::string& crop_key, const Vec3d& eye) {
  std::lock_guard lock(mutex_);
  const std::string key = scene->id + "|" + crop_key;
  std::shared_ptr<Entry>& slot = entries_[key];
  if (!slot) {
    slot = std::make_shared<Entry>();
    slot->key = key;
    slot->scene = std::move(scene);
    slot->crop = crop;
    slot->crop_key = crop_key;
  }
  const std::shared_ptr<Entry> entry = slot;
  ++entry->views;
  touched(*entry);
  const std::uint64_t id = next_view_++;
  ViewHint hint{{}, eye, {}, false};
  if (entry->bake) entry->bake->hint(id, std::move(hint));
  else if (!entry->result && entry->unavailable.empty()) entry->pending[id] = std::move(hint);
  if (running_ && running_ != entry) preempt_.store(true);  // the newest crop first
  wake_.notify_one();
  return std::shared_ptr<LiveView>(new LiveView(*this, entry, id));
}

void LiveBakeService::detach(Entry& entry, std::uint64_t view) {
  std::lock_guard lock(mutex_);
  --entry.views;
  if (entry.bake) entry.bake->forget_view(view);
  entry.pending.erase(view);
  if (entry.views == 0) {
    if (running_.get() == &entry) preempt_.store(true);  // nobody looks: stop within one task
    // Nothing built yet (a crop flood's intermediate crops): nothing worth keeping.
    if (!entry.bake && !entry.result && running_.get() != &entry) entries_.erase(entry.key);
  }
  wake_.notify_one();
}

void LiveBakeService::touched(Entry& entry) { entry.last_active = ++tick_; }

std::shared_ptr<LiveView::Entry> LiveBakeService::pick_locked() const {
  std::shared_ptr<Entry> best;
  for (const auto& [key, e] : entries_)
    if (e->views > 0 && !e->result && e->unavailable.empty() && (!best || e->last_active > best->last_active)) best = e;
  return best;
}

void LiveBakeService::evict_locked(std::size_t need) {
  while (charged_ + need > config_.memory_limit) {
    auto victim = entries_.end();
    for (auto it = entries_.begin(); it != entries_.end(); ++it)
      if (it->second->views == 0 && it->second->charged > 0 && it->second != running_ &&
          (victim == entries_.end() || it->second->last_active < victim->second->last_active))
        victim = it;
    if (victim == entries_.end()) return;
    charged_ -= victim->second->charged;
    victim->second->charged = 0;
    entries_.erase(victim);
    ++evictions_;
  }
}

void LiveBakeService::notify(bool now) {
  const Clock::time_point t = Clock::now();
  if (!now && t - last_notify_ < config_.notify_interval) return;
  last_notify_ = t;
  if (notify_) notify_();
}

namespace {
std::string mib(std::size_t bytes) { return std::to_string((bytes + (1u << 20) - 1) >> 20) + " MiB"; }
}  // namespace

void LiveBakeService::build(const std::shared_ptr<Entry>& entry) {
  const auto give_up = [&](const std::string& why) {
    {
      std::lock_guard lock(mutex_);
      entry->unavailable = why;
      entry->bake.reset();
      entry->pending.clear();
      charged_ -= entry->charged;
      entry->charged = 0;
    }
    entry->version.fetch_add(1, std::memory_order_release);
    notify(true);
  };
  std::shared_ptr<const SphereBvh> bvh;
  try {
    arena_.execute([&] { bvh = entry->scene->bvhs.get(entry->crop, entry->crop_key); });
  } catch (const std::exception& e) {
    return give_up(std::string("live ao unavailable: ") + e.what());
  }
  const std::size_t n = bvh->size();
  if (n == 0) return give_up("live ao unavailable: the crop selects no particles");
  if (adopt_done(entry, n)) return;
  const std::size_t need = LiveBake::memory_estimate(n, config_.settings, config_.bake) +
                           static_cast<std::size_t>(std::max<std::int64_t>(0, bvh->stats().bvh_bytes)) + bvh->stats().buffer_bytes;
  {
    std::lock_guard lock(mutex_);
    evict_locked(need);
    if (charged_ + need > config_.memory_limit) {
      const bool alone = need > config_.memory_limit;
      bvh.reset();
      entry->unavailable = "live ao unavailable: the crop's " + std::to_string(n) + " particles need " + mib(need) +
                           " for live textures, " + (alone ? "above" : "beyond what other views leave of") +
                           " the server's limit of " + mib(config_.memory_limit) + " (serve --live-ao-memory); bake it as a job";
      entry->pending.clear();
      entry->version.fetch_add(1, std::memory_order_release);
      notify(true);
      return;
    }
    charged_ += need;
    entry->charged = need;
    entry->particles = n;
  }
  std::shared_ptr<LiveBake> bake;
  auto selection = std::make_shared<std::vector<std::uint32_t>>(n);
  for (std::uint32_t p = 0; p < n; ++p) (*selection)[p] = bvh->particle(p);
  try {
    arena_.execute([&] { bake = std::make_shared<LiveBake>(bvh, entry->crop, config_.settings, config_.bake); });
    reuse(*entry, *bake, *selection);
  } catch (const std::exception& e) {
    return give_up(std::string("live ao unavailable: ") + e.what());
  }
  {
    std::lock_guard lock(mutex_);
    entry->rows = bake->rows();
    entry->selection = std::move(selection);
    entry->reused = bake->reused();
    entry->provisional = bake->provisional();
    for (auto& [view, hint] : entry->pending) bake->hint(view, std::move(hint));
    entry->pending.clear();
    entry->bake = std::move(bake);
    entry->started = Clock::now();
  }
  entry->version.fetch_add(1, std::memory_order_release);
  notify(false);
}

void LiveBakeService::reuse(const Entry& entry, LiveBake& bake, const std::vector<std::uint32_t>& selection) {
  // Unbounded rays: nothing is provably unchanged; stand-ins only if asked for.
  if (!config_.settings.max_distance && !config_.reuse_beyond) return;
  // The donor: the most recently viewed bake of another crop of this scene, else of this crop in
  // another step of the same series (a step change: what did not move keeps its texture).
  const auto same_series = [&](const Entry& e) {
    const auto& a = e.scene->step;
    const auto& b = entry.scene->step;
    return a && b && a->series_id == b->series_id && e.crop_key == entry.crop_key;
  };
  std::shared_ptr<const RowSpill> rows;
  std::shared_ptr<const std::vector<std::uint32_t>> donor;
  std::shared_ptr<const CatalogScene> donor_scene;
  {
    std::lock_guard lock(mutex_);
    std::uint64_t newest = 0;
    bool same_scene = false;
    for (const auto& [key, e] : entries_) {
      if (e.get() == &entry || !e->rows || !e->selection) continue;
      const bool scene_match = e->scene == entry.scene;
      if (!scene_match && !same_series(*e)) continue;
      // A crop of the same scene first (exact_reuse keeps more: nothing moved), then the newest.
      if ((scene_match && !same_scene) || (scene_match == same_scene && e->last_active >= newest)) {
        newest = e->last_active;
        same_scene = scene_match;
        rows = e->rows;
        donor = e->selection;
        donor_scene = e->scene;
      }
    }
  }
  if (!rows) return;
  const bool same_scene = donor_scene == entry.scene;
  if (config_.settings.max_distance) {
    bake.take_rows(*rows, same_scene ? exact_reuse(entry.scene->scene, *donor, selection, config_.settings)
                                     : step_reuse(donor_scene->scene, *donor, entry.scene->scene, selection, config_.settings));
    return;
  }
  const double beyond = *config_.reuse_beyond;
  const std::vector<ReusePair> pairs = same_scene ? approximate_reuse(entry.scene->scene, *donor, selection, config_.settings, beyond)
                                                  : approximate_step_reuse(donor_scene->scene, *donor, entry.scene->scene, selection,
                                                                           config_.settings, beyond);
  arena_.execute([&] { bake.take_provisional_rows(*rows, pairs); });
}

bool LiveBakeService::adopt_done(const std::shared_ptr<Entry>& entry, std::size_t particles) {
  if (!jobs_) return false;
  // A bake of this crop with these settings finished before (a converged live bake since
  // dropped for memory, or a REST job): loading its file is much faster than baking again.
  std::shared_ptr<const SceneTextures> textures;
  std::string bake_id;
  try {
    const std::optional<Job> done = jobs_->find_done(job_key(JobRequest{entry->scene->id, entry->scene->hash, entry->crop, config_.settings}));
    if (!done) return false;
    arena_.execute([&] {
      textures = std::make_shared<const SceneTextures>(
          load_textures_for(done->result_path, entry->scene->scene, entry->crop, particles, config_.texture_tolerance, config_.texture_storage), entry->crop, done->id);
    });
    bake_id = done->id;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vicinity: live ao: the done bake of crop %s could not be loaded (%s); baking it again\n", entry->crop_key.c_str(),
                 e.what());
    return false;
  }
  {
    std::lock_guard lock(mutex_);
    entry->pending.clear();
    entry->particles = particles;
    entry->result = textures;
    entry->bake_id = bake_id;
    entry->charged = textures->set(particles).memory_bytes();
    charged_ += entry->charged;
    evict_locked(0);
  }
  entry->version.fetch_add(1, std::memory_order_release);
  notify(true);
  return true;
}

void LiveBakeService::finish(const std::shared_ptr<Entry>& entry) {
  std::shared_ptr<LiveBake> bake;
  {
    std::lock_guard lock(mutex_);
    bake = entry->bake;
  }
  if (!bake || !bake->converged()) return;
  // The textures first: the sessions switch to them now. The job is recorded as running, so a
  // POST for it while the saver writes the file waits for that file instead of baking again.
  std::shared_ptr<const SceneTextures> textures;
  std::optional<JobStore::Adoption> adoption;
  std::string failure;
  try {
    if (jobs_) adoption = jobs_->begin_adoption({entry->scene->id, entry->scene->hash, entry->crop, config_.settings}, bake->particles(), bake->rays());
    textures = std::make_shared<const SceneTextures>(bake->build_texture_set(config_.texture_tolerance, config_.texture_storage), entry->crop,
                                                     adoption ? adoption->job.id : std::string());
  } catch (const std::exception& e) {
    failure = std::string("live ao: the converged bake could not be kept: ") + e.what();
    if (adoption && adoption->save) {
      try {
        jobs_->fail(adoption->job.id, failure);
      } catch (const std::exception&) {  // the store's own error: the job is requeued at the next start
      }
    }
  }
  const bool save = textures && adoption && adoption->save;
  {
    std::lock_guard lock(mutex_);
    charged_ -= entry->charged;
    entry->charged = 0;
    entry->rays = bake->rays();
    entry->seconds = std::chrono::duration<double>(Clock::now() - entry->started).count();
    entry->bake.reset();
    if (textures) {
      entry->result = textures;
      entry->bake_id = textures->bake_id();
      entry->saving = save;
      // The live textures go with the bake; the saver reads the rows from the spill (on disk).
      entry->charged = textures->set(bake->particles()).memory_bytes() + entry->selection->size() * sizeof(std::uint32_t);
      charged_ += entry->charged;
      if (save) {
        saves_.push_back({entry, bake->rows(), bake->bvh_ptr(), adoption->job.id});
        save_wake_.notify_one();
      }
    } else {
      entry->unavailable = failure;
    }
  }
  entry->version.fetch_add(1, std::memory_order_release);
  notify(true);
}

void LiveBakeService::save_loop() {
  setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 19);  // as the bake thread
  std::unique_lock lock(mutex_);
  for (;;) {
    save_wake_.wait(lock, [&] { return !saves_.empty() || saver_stopping_; });
    if (saves_.empty()) return;  // stopping, every save written
    const PendingSave pending = saves_.front();
    lock.unlock();
    save(pending);
    lock.lock();
    saves_.pop_front();
    idle_.notify_all();
  }
}

// As a bake job does (jobs/JobRunner.cpp): the saved file's render-ready cache beside it, so
// that a session after a restart, or once this bake was dropped for memory, reads the cache
// instead of decoding the file. It only saves time: a failure is logged, the job stays done.
void LiveBakeService::keep_texture_cache(const std::string& job_id, std::size_t particles) {
  const std::optional<Job> job = jobs_->get(job_id);
  if (!job) return;
  try {
    write_texture_cache_for(job->result_path, particles, config_.texture_storage);  // the storage sessions load
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vicinity: %s: its texture cache was not written: %s\n", job->result_path.c_str(), e.what());
  }
}

void LiveBakeService::save(const PendingSave& pending) {
  std::string problem;
  // A name recover() removes if the server dies before complete_adoption() renames it.
  const std::filesystem::path path = jobs_->results_dir() / ("live.tmp-" + std::to_string(::getpid()) + "-" + pending.job_id + ".exr");
  try {
    LiveBake::write_file(*pending.rows, *pending.bvh, pending.entry->crop, config_.settings, path.string());
    if (!jobs_->complete_adoption(pending.job_id, path)) problem = "not saved: bake job " + pending.job_id + " was cancelled";
    else keep_texture_cache(pending.job_id, pending.bvh->size());
  } catch (const std::exception& e) {
    problem = std::string("not saved: ") + e.what();
    std::error_code ec;
    std::filesystem::remove(path, ec);
    try {
      jobs_->fail(pending.job_id, "the converged live bake could not be saved: " + std::string(e.what()));
    } catch (const std::exception&) {  // the store's own error: the job is requeued at the next start
    }
  }
  Entry& entry = *pending.entry;
  {
    std::lock_guard lock(mutex_);
    entry.saving = false;
    entry.save_error = problem;
  }
  entry.version.fetch_add(1, std::memory_order_release);
  notify(true);
}

void LiveBakeService::run() {
  // Below interactive frames in the kernel's eyes too: the arena's priority only orders TBB's
  // own workers (as the job runner's bake thread, jobs/JobRunner.cpp).
  setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 19);
  for (;;) {
    std::shared_ptr<Entry> entry;
    std::shared_ptr<LiveBake> bake;
    {
      std::unique_lock lock(mutex_);
      for (;;) {
        if (stopping_) return;
        entry = pick_locked();
        if (entry) break;
        working_ = false;
        running_.reset();
        idle_.notify_all();
        wake_.wait(lock);
      }
      working_ = true;
      running_ = entry;
      preempt_.store(false);
      bake = entry->bake;
    }
    if (!bake) {
      build(entry);
      continue;
    }
    bool more = true;
    const std::uint64_t estimated_before = bake->estimated(), full_before = bake->full(), milestones = bake->milestones();
    try {
      arena_.execute([&] { more = bake->step(&preempt_); });
    } catch (const std::exception& e) {
      {
        std::lock_guard lock(mutex_);
        entry->unavailable = std::string("live ao failed: ") + e.what();
        entry->bake.reset();
        charged_ -= entry->charged;
        entry->charged = 0;
      }
      entry->version.fetch_add(1, std::memory_order_release);
      notify(true);
      continue;
    }
    {
      std::lock_guard lock(mutex_);
      ++steps_;
      estimates_ += bake->estimated() - estimated_before;
      full_textures_ += bake->full() - full_before;
    }
    entry->version.fetch_add(1, std::memory_order_release);
    if (!more) finish(entry);
    else notify(bake->milestones() != milestones);  // the visible particles are done: show it now
  }
}

LiveBakeService::Stats LiveBakeService::stats() const {
  std::lock_guard lock(mutex_);
  Stats s;
  s.bakes = entries_.size();
  for (const auto& [key, e] : entries_) s.built += e->bake || e->result;
  s.charged_bytes = charged_;
  s.evictions = evictions_;
  s.steps = steps_;
  s.estimates = estimates_;
  s.full_textures = full_textures_;
  return s;
}

bool LiveBakeService::wait_idle(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  return idle_.wait_for(lock, timeout, [&] { return !working_ && !pick_locked() && saves_.empty(); });
}

}  // namespace vicinity
