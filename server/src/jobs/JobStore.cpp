#include "jobs/JobStore.h"

#include <chrono>
#include <random>
#include <system_error>

#include "jobs/JobParams.h"
#include "jobs/Sqlite.h"
#include "scene/SceneHash.h"
#include "textures/TextureCache.h"

namespace vicinity {

namespace fs = std::filesystem;

namespace {

constexpr const char* kColumns =
    "id, key, scene, crop, params, state, progress, particles_done, rays, error, result_path, cancel_requested, "
    "created_ms, started_ms, finished_ms";

std::int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

Job read_job(const sqlite::Statement& st) {
  Job j;
  j.id = st.text(0);
  j.key = st.text(1);
  j.scene = st.text(2);
  j.crop = st.text(3);
  j.params = st.text(4);
  j.state = job_state_from(st.text(5)).value_or(JobState::failed);  // the CHECK constraint allows no other
  j.progress = st.real(6);
  j.particles_done = static_cast<std::uint64_t>(st.integer(7));
  j.rays = static_cast<std::uint64_t>(st.integer(8));
  j.error = st.text(9);
  j.result_path = st.text(10);
  j.cancel_requested = st.integer(11) != 0;
  j.created_ms = st.integer(12);
  j.started_ms = st.optional_integer(13);
  j.finished_ms = st.optional_integer(14);
  return j;
}

std::string state_list(std::initializer_list<JobState> states) {
  std::string out;
  for (JobState s : states) out += std::string(out.empty() ? "'" : ", '") + to_string(s) + "'";
  return out;
}

std::string or_list(std::initializer_list<JobState> states) {
  std::string out;
  for (JobState s : states) out += std::string(out.empty() ? "" : " or ") + to_string(s);
  return out;
}

// Removes `path`, its TextureFileWriter/AtomicFile temporaries ("PATH.tmp-XXXXXX") and the caches
// of its loaded texels (textures/TextureCache.h); returns how many.
std::size_t remove_result_files(const fs::path& path) {
  std::size_t removed = remove_texture_caches(path);
  std::error_code ec;
  if (fs::remove(path, ec)) ++removed;
  const std::string prefix = path.filename().string() + ".tmp-";
  for (const auto& entry : fs::directory_iterator(path.parent_path(), ec))
    if (entry.path().filename().string().starts_with(prefix) && fs::remove(entry.path(), ec)) ++removed;
  return removed;
}

}  // namespace

const char* to_string(JobState state) {
  switch (state) {
    case JobState::queued: return "queued";
    case JobState::running: return "running";
    case JobState::done: return "done";
    case JobState::failed: return "failed";
    case JobState::cancelled: return "cancelled";
  }
  return "?";
}

std::optional<JobState> job_state_from(const std::string& name) {
  for (JobState s : {JobState::queued, JobState::running, JobState::done, JobState::failed, JobState::cancelled})
    if (name == to_string(s)) return s;
  return std::nullopt;
}

std::string job_key(std::uint64_t scene_hash, const std::string& crop, const std::string& params) {
  return hash_hex(scene_hash) + "|" + crop + "|" + params;
}

std::string job_key(const JobRequest& request) {
  return job_key(request.scene_hash, describe(request.crop), canonical_params(request.settings));
}

JobStore::JobStore(fs::path state_dir, JobLimits limits) : dir_(std::move(state_dir)), limits_(limits) {
  std::error_code ec;
  fs::create_directories(results_dir(), ec);
  if (ec) throw InputError(dir_.string() + ": cannot create the job state directory: " + ec.message());
  db_ = std::make_unique<sqlite::Database>(database_path().string());
  migrate();
  std::random_device random;
  counter_ = (static_cast<std::uint64_t>(random()) << 32) ^ random();
}

JobStore::~JobStore() = default;

// Each step takes the schema from version N-1 to N in one transaction with the user_version
// pragma, so a crash during a migration leaves the previous version intact.
void JobStore::migrate() {
  std::lock_guard lock(mutex_);
  const auto version = [&] {
    sqlite::Statement st(*db_, "PRAGMA user_version");
    st.step();
    return static_cast<int>(st.integer(0));
  };
  const int found = version();
  if (found > kSchemaVersion)
    throw InputError(database_path().string() + ": job database has schema version " + std::to_string(found) +
                     ", newer than this server's " + std::to_string(kSchemaVersion));
  const char* steps[] = {
      // 1: the jobs table.
      "CREATE TABLE jobs ("
      " id TEXT PRIMARY KEY NOT NULL,"
      " key TEXT NOT NULL,"
      " scene TEXT NOT NULL,"
      " crop TEXT NOT NULL,"
      " params TEXT NOT NULL,"
      " state TEXT NOT NULL CHECK (state IN ('queued', 'running', 'done', 'failed', 'cancelled')),"
      " progress REAL NOT NULL DEFAULT 0 CHECK (progress >= 0 AND progress <= 1),"
      " particles_done INTEGER NOT NULL DEFAULT 0,"
      " rays INTEGER NOT NULL DEFAULT 0,"
      " error TEXT NOT NULL DEFAULT '',"
      " result_path TEXT NOT NULL,"
      " created_ms INTEGER NOT NULL,"
      " started_ms INTEGER,"
      " finished_ms INTEGER);"
      "CREATE INDEX jobs_by_state ON jobs(state);"
      "CREATE INDEX jobs_by_key ON jobs(key);",
      // 2: cancel requests of running jobs, and at most one active job per key.
      "ALTER TABLE jobs ADD COLUMN cancel_requested INTEGER NOT NULL DEFAULT 0;"
      "CREATE UNIQUE INDEX jobs_active_key ON jobs(key) WHERE state IN ('queued', 'running');",
      // 3: the jobs that ended since a time (progress pushes), without a scan of the whole history.
      "CREATE INDEX jobs_by_finished ON jobs(finished_ms);",
  };
  static_assert(std::size(steps) == kSchemaVersion);
  for (int v = found; v < kSchemaVersion; ++v) {
    sqlite::Transaction t(*db_);
    db_->exec(steps[v]);
    db_->exec("PRAGMA user_version = " + std::to_string(v + 1));
    t.commit();
  }
}

std::string JobStore::new_id() {
  // splitmix64 of a random start plus a counter, mixed with the time: unique in practice, and
  // the PRIMARY KEY turns the impossible collision into an error rather than a lost job.
  std::uint64_t z = (counter_ += 0x9e3779b97f4a7c15ull) ^ static_cast<std::uint64_t>(now_ms());
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return hash_hex(z ^ (z >> 31));
}

std::optional<Job> JobStore::select_one(const char* where, const std::string& value) {
  sqlite::Statement st(*db_, (std::string("SELECT ") + kColumns + " FROM jobs WHERE " + where + " ORDER BY rowid DESC LIMIT 1").c_str());
  st.bind(1, value);
  if (!st.step()) return std::nullopt;
  return read_job(st);
}

JobStore::Submitted JobStore::submit(const JobRequest& request) {
  Job job = new_job(request);  // validates the settings first
  if (request.scene.empty()) throw InputError(InputLocation{"bake request", std::nullopt, std::nullopt, "scene"}, "must not be empty");
  const std::string& key = job.key;

  std::lock_guard lock(mutex_);
  sqlite::Transaction t(*db_);
  if (auto done = select_one("key = ?1 AND state = 'done'", key); done && fs::exists(done->result_path)) return {*done, true};
  if (auto active = select_one("key = ?1 AND state IN ('queued', 'running')", key)) return {*active, true};
  {
    sqlite::Statement count(*db_, "SELECT count(*) FROM jobs WHERE state = 'queued'");
    count.step();
    const auto queued = static_cast<std::size_t>(count.integer(0));
    if (queued >= limits_.max_queued)
      throw QueueFullError("the bake queue is full: " + std::to_string(queued) + " jobs are queued (at most " +
                           std::to_string(limits_.max_queued) + "); retry when some have finished");
  }
  job.id = new_id();
  job.result_path = (results_dir() / (job.id + ".exr")).string();
  job.created_ms = now_ms();
  sqlite::Statement insert(*db_,
                           "INSERT INTO jobs (id, key, scene, crop, params, state, result_path, created_ms) "
                           "VALUES (?1, ?2, ?3, ?4, ?5, 'queued', ?6, ?7)");
  insert.bind(1, job.id).bind(2, job.key).bind(3, job.scene).bind(4, job.crop).bind(5, job.params).bind(6, job.result_path);
  insert.bind(7, job.created_ms).run();
  t.commit();
  return {job, false};
}

Job JobStore::new_job(const JobRequest& request) {
  if (const std::string problem = request.settings.validate(); !problem.empty()) throw InputError("bake params: " + problem);
  Job job;
  job.scene = request.scene;
  job.crop = describe(request.crop);
  job.params = canonical_params(request.settings);
  job.key = job_key(request.scene_hash, job.crop, job.params);
  return job;
}

JobStore::Adoption JobStore::begin_adoption(const JobRequest& request, std::uint64_t particles, std::uint64_t rays) {
  Job job = new_job(request);
  const std::string& key = job.key;
  std::lock_guard lock(mutex_);
  sqlite::Transaction t(*db_);
  if (auto done = select_one("key = ?1 AND state = 'done'", key); done && fs::exists(done->result_path)) return {*done, false};
  if (auto running = select_one("key = ?1 AND state = 'running'", key)) return {*running, false};
  const std::int64_t now = now_ms();
  const auto counts = [&](const std::string& id) {
    sqlite::Statement st(*db_,
                         "UPDATE jobs SET state = 'running', progress = 1, particles_done = ?2, rays = ?3, started_ms = ?4 "
                         "WHERE id = ?1");
    st.bind(1, id).bind(2, static_cast<std::int64_t>(particles)).bind(3, static_cast<std::int64_t>(rays)).bind(4, now).run();
  };
  if (auto queued = select_one("key = ?1 AND state = 'queued'", key)) {
    counts(queued->id);
    t.commit();
    return {*select_one("id = ?1", queued->id), true};
  }
  job.id = new_id();
  job.result_path = (results_dir() / (job.id + ".exr")).string();
  sqlite::Statement insert(*db_,
                           "INSERT INTO jobs (id, key, scene, crop, params, state, result_path, created_ms) "
                           "VALUES (?1, ?2, ?3, ?4, ?5, 'running', ?6, ?7)");
  insert.bind(1, job.id).bind(2, job.key).bind(3, job.scene).bind(4, job.crop).bind(5, job.params).bind(6, job.result_path);
  insert.bind(7, now).run();
  counts(job.id);
  t.commit();
  return {*select_one("id = ?1", job.id), true};
}

bool JobStore::complete_adoption(const std::string& id, const fs::path& file) {
  std::lock_guard lock(mutex_);
  sqlite::Transaction t(*db_);
  const auto job = select_one("id = ?1", id);
  std::error_code ec;
  if (!job || job->state != JobState::running) {
    fs::remove(file, ec);
    return false;
  }
  if (job->cancel_requested) {
    fs::remove(file, ec);
    sqlite::Statement st(*db_, "UPDATE jobs SET state = 'cancelled', error = 'cancelled while running', finished_ms = ?2 WHERE id = ?1");
    st.bind(1, id).bind(2, now_ms()).run();
    t.commit();
    return false;
  }
  fs::rename(file, job->result_path);
  sqlite::Statement st(*db_, "UPDATE jobs SET state = 'done', finished_ms = ?2 WHERE id = ?1");
  st.bind(1, id).bind(2, now_ms()).run();
  t.commit();
  return true;
}

std::optional<Job> JobStore::get(const std::string& id) {
  std::lock_guard lock(mutex_);
  return select_one("id = ?1", id);
}

std::optional<Job> JobStore::find_done(const std::string& key) {
  std::lock_guard lock(mutex_);
  return select_one("key = ?1 AND state = 'done'", key);
}

std::optional<Job> JobStore::find_done_for(std::uint64_t scene_hash, const std::string& crop) {
  // Keys start "hash|crop|": a range over the key index, whatever the params.
  std::string lo = job_key(scene_hash, crop, "");
  std::string hi = lo;
  hi.back() = static_cast<char>(hi.back() + 1);
  std::lock_guard lock(mutex_);
  sqlite::Statement st(*db_, (std::string("SELECT ") + kColumns +
                              " FROM jobs WHERE key >= ?1 AND key < ?2 AND state = 'done' ORDER BY finished_ms DESC LIMIT 1")
                                 .c_str());
  st.bind(1, lo).bind(2, hi);
  if (!st.step()) return std::nullopt;
  return read_job(st);
}

std::vector<Job> JobStore::list(std::optional<JobState> state) {
  std::lock_guard lock(mutex_);
  std::string sql = std::string("SELECT ") + kColumns + " FROM jobs" + (state ? " WHERE state = ?1" : "") + " ORDER BY rowid";
  sqlite::Statement st(*db_, sql.c_str());
  if (state) st.bind(1, std::string(to_string(*state)));
  std::vector<Job> out;
  while (st.step()) out.push_back(read_job(st));
  return out;
}

std::vector<Job> JobStore::finished_since(std::int64_t since_ms) {
  std::lock_guard lock(mutex_);
  sqlite::Statement st(*db_, (std::string("SELECT ") + kColumns + " FROM jobs WHERE finished_ms >= ?1 ORDER BY finished_ms, rowid").c_str());
  st.bind(1, since_ms);
  std::vector<Job> out;
  while (st.step()) out.push_back(read_job(st));
  return out;
}

std::optional<Job> JobStore::claim_next() {
  std::lock_guard lock(mutex_);
  sqlite::Transaction t(*db_);
  sqlite::Statement count(*db_, "SELECT count(*) FROM jobs WHERE state = 'running'");
  count.step();
  if (static_cast<std::size_t>(count.integer(0)) >= limits_.max_running) return std::nullopt;
  sqlite::Statement next(*db_, (std::string("SELECT ") + kColumns + " FROM jobs WHERE state = 'queued' ORDER BY rowid LIMIT 1").c_str());
  if (!next.step()) return std::nullopt;
  Job job = read_job(next);
  job.state = JobState::running;
  job.started_ms = now_ms();
  sqlite::Statement update(*db_, "UPDATE jobs SET state = 'running', started_ms = ?1 WHERE id = ?2 AND state = 'queued'");
  update.bind(1, *job.started_ms).bind(2, job.id).run();
  t.commit();
  return job;
}

bool JobStore::update_progress(const std::string& id, double progress, std::uint64_t particles_done, std::uint64_t rays) {
  std::lock_guard lock(mutex_);
  sqlite::Statement st(*db_, "UPDATE jobs SET progress = ?1, particles_done = ?2, rays = ?3 WHERE id = ?4 AND state = 'running'");
  const double clamped = progress >= 0 ? (progress <= 1 ? progress : 1.0) : 0.0;  // also maps NaN to 0
  st.bind(1, clamped).bind(2, static_cast<std::int64_t>(particles_done)).bind(3, static_cast<std::int64_t>(rays)).bind(4, id).run();
  return db_->changes() > 0;
}

void JobStore::transition(const std::string& id, std::initializer_list<JobState> from, JobState to, const std::string& error) {
  std::lock_guard lock(mutex_);
  sqlite::Transaction t(*db_);
  std::string sql = "UPDATE jobs SET state = ?1, error = ?2";
  const bool stamps = to != JobState::queued;
  if (to == JobState::queued)
    sql += ", progress = 0, particles_done = 0, rays = 0, started_ms = NULL, finished_ms = NULL, cancel_requested = 0";
  else sql += to == JobState::running ? ", started_ms = ?4" : ", finished_ms = ?4";
  if (to == JobState::done) sql += ", progress = 1";
  sql += " WHERE id = ?3 AND state IN (" + state_list(from) + ")";
  sqlite::Statement st(*db_, sql.c_str());
  st.bind(1, std::string(to_string(to))).bind(2, error).bind(3, id);
  if (stamps) st.bind(4, now_ms());
  st.run();
  if (db_->changes() == 0) {
    const auto job = select_one("id = ?1", id);
    if (!job) throw JobNotFound("bake job " + id + " does not exist");
    throw JobStateError("bake job " + id + " is " + to_string(job->state) + ": it cannot become " + to_string(to) +
                        " (only a " + or_list(from) + " job can)");
  }
  t.commit();
}

void JobStore::finish(const std::string& id) { transition(id, {JobState::running}, JobState::done); }
void JobStore::fail(const std::string& id, const std::string& message) {
  transition(id, {JobState::queued, JobState::running}, JobState::failed, message);
}
void JobStore::mark_cancelled(const std::string& id) { transition(id, {JobState::running}, JobState::cancelled, "cancelled while running"); }
void JobStore::requeue(const std::string& id) { transition(id, {JobState::running}, JobState::queued); }

JobState JobStore::cancel(const std::string& id) {
  {
    std::lock_guard lock(mutex_);
    sqlite::Transaction t(*db_);
    const auto job = select_one("id = ?1", id);
    if (!job) throw JobNotFound("bake job " + id + " does not exist");
    if (job->state == JobState::running) {
      sqlite::Statement st(*db_, "UPDATE jobs SET cancel_requested = 1 WHERE id = ?1 AND state = 'running'");
      st.bind(1, id).run();
      t.commit();
      return JobState::running;
    }
    if (job->state != JobState::queued)
      throw JobStateError("bake job " + id + " is " + to_string(job->state) + ": only a queued or running job can be cancelled");
  }
  transition(id, {JobState::queued}, JobState::cancelled, "cancelled before it started");
  return JobState::cancelled;
}

JobStore::Recovery JobStore::recover() {
  std::lock_guard lock(mutex_);
  Recovery r;
  sqlite::Transaction t(*db_);
  std::vector<Job> running, done;
  {
    sqlite::Statement st(*db_, (std::string("SELECT ") + kColumns + " FROM jobs WHERE state IN ('running', 'done')").c_str());
    while (st.step()) (st.text(5) == "running" ? running : done).push_back(read_job(st));
  }
  const std::int64_t now = now_ms();
  for (const Job& job : running) {
    // Restart from scratch: the result (partial, or complete but never marked done) is redone.
    r.temporaries_removed += remove_result_files(job.result_path);
    if (job.cancel_requested) {
      sqlite::Statement st(*db_,
                           "UPDATE jobs SET state = 'cancelled', error = 'cancelled while running (the server stopped before "
                           "the bake did)', finished_ms = ?2 WHERE id = ?1");
      st.bind(1, job.id).bind(2, now).run();
    } else {
      sqlite::Statement st(*db_,
                           "UPDATE jobs SET state = 'queued', progress = 0, particles_done = 0, rays = 0, started_ms = NULL, "
                           "finished_ms = NULL WHERE id = ?1");
      st.bind(1, job.id).run();
    }
    ++(job.cancel_requested ? r.cancelled : r.requeued);
  }
  for (const Job& job : done) {
    if (fs::exists(job.result_path)) continue;
    sqlite::Statement st(*db_, "UPDATE jobs SET state = 'failed', error = ?2 WHERE id = ?1");
    st.bind(1, job.id).bind(2, "the result file " + job.result_path + " was missing when the job queue was reopened").run();
    ++r.failed;
  }
  // Temporaries of jobs in any other state (a crash between a writer's rename and its cleanup).
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(results_dir(), ec))
    if (entry.path().filename().string().find(".tmp-") != std::string::npos && fs::remove(entry.path(), ec)) ++r.temporaries_removed;
  t.commit();
  return r;
}

}  // namespace vicinity
