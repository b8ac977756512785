#include "jobs/JobRunner.h"

#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <exception>

#include "bake/BakeToFile.h"
#include "jobs/JobParams.h"
#include "textures/LoadTextures.h"

namespace vicinity {

void check_geometry(const Job& job, std::uint64_t scene_hash) {
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(scene_hash));
  if (job.key.compare(0, 16, hash) != 0)
    throw InputError("scene '" + job.scene + "' is not the geometry this bake was submitted for (its file changed; " +
                     "geometry hash now " + hash + ", submitted " + job.key.substr(0, 16) + "): submit the bake again");
}

BakeFunction registry_bake_function(SceneRegistry& scenes, TextureStorage storage) {
  return [&scenes, storage](const Job& job, BakeProgress& progress, const std::string& output_path) {
    const BakeSettings settings = parse_params(job.params);
    const Crop crop = parse_crop(job.crop);
    check_geometry(job, scenes.geometry_hash(job.scene));
    const std::shared_ptr<const SphereBvh> bvh = scenes.bvh(job.scene, crop);
    const BakeResult result = bake_to_file(*bvh, crop, settings, progress, output_path);
    if (result.cancelled) return result;  // no file
    // The first session to use the result reads its cache instead of decoding the file. The
    // cache only saves time: a failure to write it is not the job's.
    try {
      write_texture_cache_for(output_path, bvh->size(), storage);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "vicinity: %s: its texture cache was not written: %s\n", output_path.c_str(), e.what());
    }
    return result;
  };
}

JobRunner::JobRunner(JobStore& store, BakeFunction bake, JobRunnerConfig config)
    : store_(store), bake_(std::move(bake)), config_(config),
      arena_(config.threads, 1, tbb::task_arena::priority::low) {
  const int n = config_.concurrent_jobs < 1 ? 1 : config_.concurrent_jobs;
  for (int i = 0; i < n; ++i) workers_.emplace_back([this] { work(); });
}

JobRunner::~JobRunner() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void JobRunner::wake() {
  {
    std::lock_guard lock(mutex_);
    ++wakes_;
  }
  wake_.notify_all();
}

// A worker thread: claims the oldest queued job, runs it, repeats; sleeps when there is none.
void JobRunner::work() {
  std::uint64_t seen = 0;
  for (;;) {
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      seen = wakes_;
    }
    std::optional<Job> job;
    try {
      job = store_.claim_next();
    } catch (const std::exception&) {
      // The database is unreadable for now (e.g. locked past busy_timeout): try again after the poll.
    }
    if (job) {
      run_one(*job);
      continue;
    }
    std::unique_lock lock(mutex_);
    wake_.wait_for(lock, config_.idle_poll, [&] { return stopping_ || wakes_ != seen; });
  }
}

// On a worker thread. The bake runs on a second thread inside the arena, while this one writes
// progress and watches for a cancel (in the store: a REST handler may have set it) or a stop.
void JobRunner::run_one(const Job& job) {
  BakeProgress progress;
  std::exception_ptr failure;
  BakeResult result;
  std::atomic<bool> finished{false};
  std::thread baker([&] {
    // This thread joins the bake arena (its reserved slot) and bakes until the job ends; TBB's
    // priorities move only its workers to the render arena. At the lowest OS priority it runs
    // when the render workers leave a core idle instead of taking a third of two cores from
    // them. (Raising a thread's nice value needs no privilege; it is never lowered again: the
    // thread ends with the job.)
    setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 19);
    try {
      arena_.execute([&] { result = bake_(job, progress, job.result_path); });
    } catch (...) {
      failure = std::current_exception();
    }
    {
      std::lock_guard lock(mutex_);
      finished = true;
    }
    wake_.notify_all();
  });
  const auto record = [&] {
    const std::uint64_t total = progress.particles_total.load(), done = progress.particles_done.load();
    const double fraction = total ? static_cast<double>(done) / static_cast<double>(total) : 0.0;
    try {
      store_.update_progress(job.id, fraction, done, progress.rays.load());
    } catch (const std::exception&) {
      // A progress write that fails (database busy) is skipped: the next one carries the same information.
    }
  };
  bool stopping = false;
  while (!finished) {
    {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, config_.progress_interval, [&] { return stopping_ || finished; });
      stopping = stopping_;
    }
    if (finished) break;
    record();
    bool cancel_requested = false;
    try {
      const auto now = store_.get(job.id);
      cancel_requested = !now || now->cancel_requested || now->state != JobState::running;
    } catch (const std::exception&) {
    }
    if (stopping || cancel_requested) progress.cancel = true;
  }
  baker.join();
  try {
    if (failure) {
      std::string message = "bake failed";
      try {
        std::rethrow_exception(failure);
      } catch (const std::exception& e) {
        message = e.what();
      } catch (...) {
      }
      store_.fail(job.id, message);
    } else if (result.cancelled) {  // a bake that completed despite a late cancel is done: its file is whole
      const auto now = store_.get(job.id);
      if (now && now->cancel_requested) store_.mark_cancelled(job.id);
      else if (now && now->state == JobState::running) store_.requeue(job.id);  // stopped by the runner's shutdown
    } else {
      record();
      store_.finish(job.id);
    }
  } catch (const std::exception&) {
    // The job stays `running` in the store; recover() at the next start requeues it.
  }
}

}  // namespace vicinity
