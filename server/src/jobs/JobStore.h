// JobStore: the persistent bake job queue, one SQLite file (`jobs.sqlite`, WAL) in a state
// directory, results under `results/` beside it. Every state change is one IMMEDIATE transaction
// whose UPDATE names the states it may start from, so an illegal transition changes nothing and
// throws JobStateError. See docs/JOBS.md for the schema, the states and recovery.
//
// Thread safety: a JobStore serialises its calls with a mutex, so the REST layer and the runner's
// threads may share one. Several processes may open the same directory (SQLite locks), but only
// one may run recover() and a JobRunner: the server owns its state directory.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "bake/BakeSettings.h"
#include "base/InputError.h"
#include "scene/Crop.h"

namespace vicinity {

namespace sqlite {
class Database;
}

enum class JobState { queued, running, done, failed, cancelled };
const char* to_string(JobState state);
std::optional<JobState> job_state_from(const std::string& name);

struct Job {
  std::string id;      // 16 hex digits
  std::string key;     // content address: scene hash | crop | params
  std::string scene;   // the scene's id (the caller's name for it)
  std::string crop;    // describe(crop)
  std::string params;  // canonical_params(settings)
  JobState state = JobState::queued;
  double progress = 0;  // 0..1
  std::uint64_t particles_done = 0, rays = 0;
  std::string error;        // failed: why; cancelled: by whom/what
  std::string result_path;  // where the file is (done) or will be
  bool cancel_requested = false;
  std::int64_t created_ms = 0;                   // Unix milliseconds
  std::optional<std::int64_t> started_ms, finished_ms;
};

// What a user asks for. `scene_hash` is geometry_hash() of the scene `scene` names.
struct JobRequest {
  std::string scene;
  std::uint64_t scene_hash = 0;
  Crop crop;
  BakeSettings settings;
};

struct JobLimits {
  std::size_t max_queued = 64;  // submit() beyond this throws QueueFullError
  std::size_t max_running = 1;  // claim_next() starts no more than this many at once
};

// The REST layer maps these to 404, 409 and 429; bad parameters are plain InputErrors (400).
class JobNotFound : public InputError {
 public:
  using InputError::InputError;
};
class JobStateError : public InputError {
 public:
  using InputError::InputError;
};
class QueueFullError : public InputError {
 public:
  using InputError::InputError;
};

std::string job_key(std::uint64_t scene_hash, const std::string& crop, const std::string& params);
std::string job_key(const JobRequest& request);  // the key submit() and begin_adoption() give that request

class JobStore {
 public:
  static constexpr int kSchemaVersion = 3;

  // Creates the directory, the database and results/ if needed, migrates an older schema and
  // refuses a newer one. Does not recover(): the owner of the directory calls that once.
  JobStore(std::filesystem::path state_dir, JobLimits limits = {});
  ~JobStore();
  JobStore(const JobStore&) = delete;
  JobStore& operator=(const JobStore&) = delete;

  struct Submitted {
    Job job;
    bool existing = false;  // an identical request was already queued, running or done
  };
  // Validates the settings (InputError naming the field), then, in one transaction: returns the
  // done job with the same key whose file exists, or the queued/running one; else inserts a new
  // queued job, or throws QueueFullError when max_queued jobs are queued.
  Submitted submit(const JobRequest& request);

  // A bake finished elsewhere (a converged live bake, live/LiveBakeService.h), in two steps, so
  // its textures are used at once while its file is still being written:
  // - begin_adoption(): the request's job is recorded as running (progress 1) before the file
  //   exists, so a POST for it meanwhile answers `existing` and waits for it; a queued job with
  //   that key becomes this running job. `save` is false, and nothing changes, when there is a
  //   done job with that key (and its file) or a running one (its runner writes the same file).
  // - complete_adoption(): `file` (complete, in the state directory's file system) is renamed to
  //   the job's result path and the job is done, in one transaction; a cancel requested meanwhile
  //   cancels it instead and removes `file`. False (and `file` removed) when the job is no longer
  //   running. A failed write calls fail(); a crash in between requeues the job (recover()).
  struct Adoption {
    Job job;
    bool save = false;  // the job is this caller's to complete
  };
  Adoption begin_adoption(const JobRequest& request, std::uint64_t particles, std::uint64_t rays);
  bool complete_adoption(const std::string& id, const std::filesystem::path& file);
  // Where complete_adoption() wants its files made (then renamed): results/, which recover() cleans of
  // stray temporaries.
  std::filesystem::path results_dir() const { return dir_ / "results"; }

  std::optional<Job> get(const std::string& id);
  std::vector<Job> list(std::optional<JobState> state = std::nullopt);  // oldest first
  std::optional<Job> find_done(const std::string& key);
  // The most recently finished done job of this geometry and crop, with any params.
  std::optional<Job> find_done_for(std::uint64_t scene_hash, const std::string& crop);
  // Jobs that became done, failed or cancelled at or after `since_ms` (Unix ms), oldest first.
  std::vector<Job> finished_since(std::int64_t since_ms);

  // queued -> running for the oldest queued job, unless max_running jobs are running.
  std::optional<Job> claim_next();
  // running only; progress is clamped to 0..1. A job no longer running is left alone (false).
  bool update_progress(const std::string& id, double progress, std::uint64_t particles_done, std::uint64_t rays);
  void finish(const std::string& id);                            // running -> done
  void fail(const std::string& id, const std::string& message);  // queued|running -> failed
  // queued -> cancelled at once; running: sets cancel_requested (the runner stops the bake and
  // calls mark_cancelled). Returns the job's state afterwards. Throws JobStateError for a job
  // that is done, failed or cancelled, JobNotFound for an unknown id.
  JobState cancel(const std::string& id);
  void mark_cancelled(const std::string& id);  // running -> cancelled
  void requeue(const std::string& id);         // running -> queued (shutdown; restart from scratch)

  struct Recovery {
    std::size_t requeued = 0, cancelled = 0, failed = 0, temporaries_removed = 0;
  };
  // After a crash: running jobs go back to queued (cancelled when a cancel was requested), their
  // partial files are removed; done jobs whose file is missing become failed with the reason;
  // stray temporaries in results/ are removed. Nothing is deleted from the table.
  Recovery recover();

  const std::filesystem::path& state_dir() const { return dir_; }
  std::filesystem::path database_path() const { return dir_ / "jobs.sqlite"; }
  const JobLimits& limits() const { return limits_; }

 private:
  void migrate();
  void transition(const std::string& id, std::initializer_list<JobState> from, JobState to, const std::string& error = {});
  std::optional<Job> select_one(const char* where, const std::string& value);
  // The key, scene, crop and params of a request's job (validated; InputError naming the field).
  static Job new_job(const JobRequest& request);
  std::string new_id();

  std::filesystem::path dir_;
  JobLimits limits_;
  std::mutex mutex_;
  std::unique_ptr<sqlite::Database> db_;
  std::uint64_t counter_ = 0;
};

}  // namespace vicinity
