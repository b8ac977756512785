// The job store against real SQLite files: schema, submit/list/get, every transition, dedup,
// limits, recovery after a simulated crash and after a process killed inside a transaction.
#include "jobs/JobStore.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include "base/TestFiles.h"
#include "jobs/JobParams.h"
#include "jobs/Sqlite.h"
#include "textures/TextureCache.h"

namespace vicinity {
namespace {

using testing::TempDir;
namespace fs = std::filesystem;

JobRequest request(int seed = 0, std::uint64_t hash = 0x1234) {
  JobRequest r;
  r.scene = "demo";
  r.scene_hash = hash;
  r.settings.seed = static_cast<std::uint64_t>(seed);
  return r;
}

int user_version(const fs::path& db) {
  sqlite::Database d(db.string());
  sqlite::Statement st(d, "PRAGMA user_version");
  st.step();
  return static_cast<int>(st.integer(0));
}

TEST(JobStore, CreatesTheSchemaAndReopens) {
  TempDir dir("jobs");
  std::string id;
  {
    JobStore store(dir.path() / "state");
    EXPECT_TRUE(fs::exists(dir.path() / "state" / "jobs.sqlite"));
    EXPECT_TRUE(fs::is_directory(dir.path() / "state" / "results"));
    id = store.submit(request()).job.id;
  }
  EXPECT_EQ(user_version(dir.path() / "state" / "jobs.sqlite"), JobStore::kSchemaVersion);
  {
    sqlite::Database d((dir.path() / "state" / "jobs.sqlite").string());
    sqlite::Statement st(d, "PRAGMA journal_mode");
    st.step();
    EXPECT_EQ(st.text(0), "wal");
  }
  JobStore again(dir.path() / "state");
  const auto job = again.get(id);
  ASSERT_TRUE(job);
  EXPECT_EQ(job->state, JobState::queued);
  EXPECT_EQ(again.list().size(), 1u);
}

TEST(JobStore, MigratesAVersion1DatabaseAndRefusesANewerOne) {
  TempDir dir("jobs");
  {
    sqlite::Database d(dir.file("jobs.sqlite"));
    // Version 1 as the first migration step creates it, with one job in it.
    d.exec("CREATE TABLE jobs (id TEXT PRIMARY KEY NOT NULL, key TEXT NOT NULL, scene TEXT NOT NULL, crop TEXT NOT NULL,"
           " params TEXT NOT NULL, state TEXT NOT NULL CHECK (state IN ('queued', 'running', 'done', 'failed', 'cancelled')),"
           " progress REAL NOT NULL DEFAULT 0 CHECK (progress >= 0 AND progress <= 1), particles_done INTEGER NOT NULL DEFAULT 0,"
           " rays INTEGER NOT NULL DEFAULT 0, error TEXT NOT NULL DEFAULT '', result_path TEXT NOT NULL,"
           " created_ms INTEGER NOT NULL, started_ms INTEGER, finished_ms INTEGER);"
           "INSERT INTO jobs (id, key, scene, crop, params, state, result_path, created_ms)"
           " VALUES ('00000000000000aa', 'k', 's', 'all', 'p', 'queued', '/nowhere.exr', 1);"
           "PRAGMA user_version = 1;");
  }
  {
    JobStore store(dir.path());
    const auto job = store.get("00000000000000aa");
    ASSERT_TRUE(job);
    EXPECT_FALSE(job->cancel_requested);
    EXPECT_EQ(job->created_ms, 1);
  }
  EXPECT_EQ(user_version(dir.path() / "jobs.sqlite"), JobStore::kSchemaVersion);
  {
    sqlite::Database d(dir.file("jobs.sqlite"));
    d.exec("PRAGMA user_version = 99");
  }
  try {
    JobStore newer(dir.path());
    FAIL() << "opened a newer schema";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("schema version 99, newer than this server's 3"), std::string::npos) << e.what();
  }
}

TEST(JobStore, SubmitListGet) {
  TempDir dir("jobs");
  JobStore store(dir.path());
  JobRequest r = request(7, 0xabcdef);
  r.crop.box = Bounds3d{{0, 0, 0}, {1, 1, 1}};
  const auto s = store.submit(r);
  EXPECT_FALSE(s.existing);
  EXPECT_EQ(s.job.id.size(), 16u);
  EXPECT_EQ(s.job.id.find_first_not_of("0123456789abcdef"), std::string::npos);
  const auto got = store.get(s.job.id);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->scene, "demo");
  EXPECT_EQ(got->crop, "box 0,0,0..1,1,1");
  EXPECT_EQ(got->params, canonical_params(r.settings));
  EXPECT_EQ(got->key, "0000000000abcdef|box 0,0,0..1,1,1|" + canonical_params(r.settings));
  EXPECT_EQ(got->result_path, (dir.path() / "results" / (s.job.id + ".exr")).string());
  EXPECT_EQ(got->state, JobState::queued);
  EXPECT_EQ(got->progress, 0.0);
  EXPECT_GT(got->created_ms, 1700000000000);
  EXPECT_FALSE(got->started_ms);
  const auto other = store.submit(request(8)).job;
  ASSERT_EQ(store.list().size(), 2u);
  EXPECT_EQ(store.list()[0].id, s.job.id);  // oldest first
  EXPECT_EQ(store.list()[1].id, other.id);
  EXPECT_EQ(store.list(JobState::queued).size(), 2u);
  EXPECT_TRUE(store.list(JobState::done).empty());
  EXPECT_FALSE(store.get("ffffffffffffffff"));
}

TEST(JobStore, BadParamsAreRejectedAtSubmitAndLeaveNoJob) {
  TempDir dir("jobs");
  JobStore store(dir.path());
  JobRequest r = request();
  r.settings.resolution = 4096;
  EXPECT_THROW(store.submit(r), InputError);
  r = request();
  r.settings.gamma = -1.f;
  EXPECT_THROW(store.submit(r), InputError);
  EXPECT_TRUE(store.list().empty());
}

TEST(JobStore, LegalTransitions) {
  TempDir dir("jobs");
  JobStore store(dir.path(), {.max_queued = 10, .max_running = 10});
  const std::string a = store.submit(request(1)).job.id;
  const std::string b = store.submit(request(2)).job.id;
  const std::string c = store.submit(request(3)).job.id;
  const std::string d = store.submit(request(4)).job.id;

  auto claimed = store.claim_next();  // queued -> running, oldest first
  ASSERT_TRUE(claimed);
  EXPECT_EQ(claimed->id, a);
  EXPECT_EQ(store.get(a)->state, JobState::running);
  EXPECT_TRUE(store.get(a)->started_ms);
  EXPECT_TRUE(store.update_progress(a, 0.5, 10, 1000));
  EXPECT_EQ(store.get(a)->progress, 0.5);
  EXPECT_EQ(store.get(a)->particles_done, 10u);
  EXPECT_EQ(store.get(a)->rays, 1000u);
  EXPECT_TRUE(store.update_progress(a, 7.0, 20, 2000));
  EXPECT_EQ(store.get(a)->progress, 1.0);  // clamped
  store.finish(a);  // running -> done
  EXPECT_EQ(store.get(a)->state, JobState::done);
  EXPECT_TRUE(store.get(a)->finished_ms);
  EXPECT_FALSE(store.update_progress(a, 0.1, 0, 0));  // not running: left alone
  EXPECT_EQ(store.get(a)->progress, 1.0);

  EXPECT_EQ(store.claim_next()->id, b);
  store.fail(b, "disk full");  // running -> failed
  EXPECT_EQ(store.get(b)->state, JobState::failed);
  EXPECT_EQ(store.get(b)->error, "disk full");

  EXPECT_EQ(store.cancel(c), JobState::cancelled);  // queued -> cancelled
  EXPECT_EQ(store.get(c)->state, JobState::cancelled);

  EXPECT_EQ(store.claim_next()->id, d);
  EXPECT_EQ(store.cancel(d), JobState::running);  // running: a request the runner honours
  EXPECT_TRUE(store.get(d)->cancel_requested);
  store.mark_cancelled(d);  // running -> cancelled
  EXPECT_EQ(store.get(d)->state, JobState::cancelled);

  const std::string e = store.submit(request(5)).job.id;
  store.fail(e, "unknown scene");  // queued -> failed
  EXPECT_EQ(store.get(e)->state, JobState::failed);

  const std::string f = store.submit(request(6)).job.id;
  EXPECT_EQ(store.claim_next()->id, f);
  store.update_progress(f, 0.3, 3, 30);
  store.requeue(f);  // running -> queued, from scratch
  EXPECT_EQ(store.get(f)->state, JobState::queued);
  EXPECT_EQ(store.get(f)->progress, 0.0);
  EXPECT_EQ(store.get(f)->particles_done, 0u);
  EXPECT_FALSE(store.get(f)->started_ms);
}

TEST(JobStore, IllegalTransitionsChangeNothingAndSayWhy) {
  TempDir dir("jobs");
  JobStore store(dir.path());
  const std::string done = store.submit(request(1)).job.id;
  store.claim_next();
  store.finish(done);
  const std::string queued = store.submit(request(2)).job.id;

  const auto message = [](auto&& f) {
    try {
      f();
    } catch (const JobStateError& e) {
      return std::string(e.what());
    }
    return std::string("allowed");
  };
  EXPECT_EQ(message([&] { store.cancel(done); }),
            "bake job " + done + " is done: only a queued or running job can be cancelled");
  EXPECT_EQ(message([&] { store.finish(done); }), "bake job " + done + " is done: it cannot become done (only a running job can)");
  EXPECT_EQ(message([&] { store.fail(done, "x"); }),
            "bake job " + done + " is done: it cannot become failed (only a queued or running job can)");
  EXPECT_NE(message([&] { store.requeue(done); }).find("is done: it cannot become queued"), std::string::npos);
  EXPECT_NE(message([&] { store.finish(queued); }).find("is queued: it cannot become done"), std::string::npos);
  EXPECT_NE(message([&] { store.mark_cancelled(queued); }).find("is queued: it cannot become cancelled"), std::string::npos);
  store.cancel(queued);
  EXPECT_NE(message([&] { store.cancel(queued); }).find("is cancelled: only a queued or running job"), std::string::npos);
  EXPECT_NE(message([&] { store.fail(queued, "x"); }).find("is cancelled"), std::string::npos);
  EXPECT_EQ(store.get(done)->state, JobState::done);
  EXPECT_EQ(store.get(done)->error, "");
  EXPECT_EQ(store.get(queued)->state, JobState::cancelled);
  EXPECT_FALSE(store.claim_next());  // nothing is queued any more
  EXPECT_THROW(store.cancel("0123456789abcdef"), JobNotFound);
  EXPECT_THROW(store.finish("0123456789abcdef"), JobNotFound);
}

TEST(JobStore, IdenticalRequestsAreOneJob) {
  TempDir dir("jobs");
  JobStore store(dir.path(), {.max_queued = 10, .max_running = 10});
  const auto first = store.submit(request(1));
  const auto again = store.submit(request(1));
  EXPECT_TRUE(again.existing);
  EXPECT_EQ(again.job.id, first.job.id);
  store.claim_next();  // running: still the same job
  EXPECT_EQ(store.submit(request(1)).job.id, first.job.id);
  EXPECT_EQ(store.list().size(), 1u);
  // Done, with its file: the finished result comes back.
  testing::write_all(first.job.result_path, "exr");
  store.finish(first.job.id);
  const auto done = store.submit(request(1));
  EXPECT_TRUE(done.existing);
  EXPECT_EQ(done.job.id, first.job.id);
  EXPECT_EQ(done.job.state, JobState::done);
  ASSERT_TRUE(store.find_done(first.job.key));
  EXPECT_EQ(store.find_done(first.job.key)->id, first.job.id);
  EXPECT_FALSE(store.find_done(job_key(1, "all", "other")));
  // Another seed, scene or crop is another job.
  EXPECT_FALSE(store.submit(request(2)).existing);
  EXPECT_FALSE(store.submit(request(1, 0x999)).existing);
  JobRequest cropped = request(1);
  cropped.crop.box = Bounds3d{{0, 0, 0}, {1, 1, 1}};
  EXPECT_FALSE(store.submit(cropped).existing);
  EXPECT_EQ(store.list().size(), 4u);
  // A failed or cancelled request is submitted afresh.
  const std::string failed = store.submit(request(3)).job.id;
  store.fail(failed, "x");
  EXPECT_NE(store.submit(request(3)).job.id, failed);
}

// A converged live bake: running (so a POST waits for it) while its file is written, then done.
TEST(JobStore, AnAdoptionRunsUntilItsFileIsCompleteThenIsDone) {
  TempDir dir("jobs");
  JobStore store(dir.path(), {.max_queued = 10, .max_running = 10});
  const JobStore::Adoption adoption = store.begin_adoption(request(1), 7, 70);
  ASSERT_TRUE(adoption.save);
  EXPECT_EQ(adoption.job.state, JobState::running);
  EXPECT_EQ(adoption.job.progress, 1.0);
  EXPECT_EQ(adoption.job.particles_done, 7u);
  EXPECT_EQ(adoption.job.rays, 70u);
  const auto meanwhile = store.submit(request(1));
  EXPECT_TRUE(meanwhile.existing);
  EXPECT_EQ(meanwhile.job.id, adoption.job.id);
  EXPECT_EQ(meanwhile.job.state, JobState::running);
  EXPECT_FALSE(store.claim_next());  // nothing for the runner to bake
  const fs::path file = store.results_dir() / "live.tmp-1.exr";
  testing::write_all(file.string(), "the converged bake");
  ASSERT_TRUE(store.complete_adoption(adoption.job.id, file));
  EXPECT_FALSE(fs::exists(file));
  const Job done = *store.get(adoption.job.id);
  EXPECT_EQ(done.state, JobState::done);
  EXPECT_TRUE(done.finished_ms.has_value());
  EXPECT_EQ(testing::read_all(done.result_path), "the converged bake");
  EXPECT_EQ(store.submit(request(1)).job.state, JobState::done);
  // Done already: nothing to save.
  const JobStore::Adoption again = store.begin_adoption(request(1), 7, 70);
  EXPECT_FALSE(again.save);
  EXPECT_EQ(again.job.id, adoption.job.id);
  // A queued job with the key is the one adopted; a running one is its runner's.
  const std::string queued = store.submit(request(2)).job.id;
  const JobStore::Adoption taken = store.begin_adoption(request(2), 1, 1);
  EXPECT_TRUE(taken.save);
  EXPECT_EQ(taken.job.id, queued);
  EXPECT_EQ(taken.job.state, JobState::running);
  const std::string claimed = store.submit(request(3)).job.id;
  ASSERT_EQ(store.claim_next()->id, claimed);
  const JobStore::Adoption theirs = store.begin_adoption(request(3), 1, 1);
  EXPECT_FALSE(theirs.save);
  EXPECT_EQ(theirs.job.id, claimed);
  EXPECT_EQ(store.list().size(), 3u);
}

TEST(JobStore, AnAdoptionCancelledOrLostInTheMiddleLeavesNoFileAndACorrectState) {
  TempDir dir("jobs");
  std::string crashed;
  {
    JobStore store(dir.path(), {.max_queued = 10, .max_running = 10});
    const std::string id = store.begin_adoption(request(1), 1, 1).job.id;
    EXPECT_EQ(store.cancel(id), JobState::running);  // the file is being written
    const fs::path file = store.results_dir() / "live.tmp-2.exr";
    testing::write_all(file.string(), "x");
    EXPECT_FALSE(store.complete_adoption(id, file));
    EXPECT_FALSE(fs::exists(file));
    EXPECT_EQ(store.get(id)->state, JobState::cancelled);
    EXPECT_FALSE(fs::exists(store.get(id)->result_path));
    // Failed while writing: a later request bakes afresh.
    const std::string failed = store.begin_adoption(request(2), 1, 1).job.id;
    store.fail(failed, "disk full");
    EXPECT_FALSE(store.complete_adoption(failed, file));
    EXPECT_NE(store.submit(request(2)).job.id, failed);
    crashed = store.begin_adoption(request(3), 1, 1).job.id;
    testing::write_all((store.results_dir() / "live.tmp-3.exr").string(), "half");
  }
  // The server died while writing: the job is baked again by the queue, the half file removed.
  JobStore store(dir.path(), {.max_queued = 10, .max_running = 10});
  const JobStore::Recovery r = store.recover();
  EXPECT_EQ(r.requeued, 1u);
  EXPECT_EQ(r.temporaries_removed, 1u);
  EXPECT_EQ(store.get(crashed)->state, JobState::queued);
}

TEST(JobStore, TheDatabaseAllowsOneActiveJobPerKey) {
  TempDir dir("jobs");
  JobStore store(dir.path());
  const Job job = store.submit(request(1)).job;
  sqlite::Database d(store.database_path().string());
  EXPECT_THROW(d.exec("INSERT INTO jobs (id, key, scene, crop, params, state, result_path, created_ms) VALUES ('x', '" + job.key +
                      "', 's', 'all', 'p', 'queued', 'r', 1)"),
               InputError);
}

TEST(JobStore, LimitsThrowQueueFullWithAClearMessage) {
  TempDir dir("jobs");
  JobStore store(dir.path(), {.max_queued = 2, .max_running = 1});
  store.submit(request(1));
  store.submit(request(2));
  try {
    store.submit(request(3));
    FAIL() << "accepted a third queued job";
  } catch (const QueueFullError& e) {
    EXPECT_STREQ(e.what(), "the bake queue is full: 2 jobs are queued (at most 2); retry when some have finished");
  }
  EXPECT_EQ(store.submit(request(1)).existing, true);  // a duplicate is not a new job: always fine
  ASSERT_TRUE(store.claim_next());
  EXPECT_FALSE(store.claim_next());  // max_running = 1
  EXPECT_EQ(store.list(JobState::queued).size(), 1u);
  EXPECT_FALSE(store.submit(request(3)).existing);  // room again
  EXPECT_THROW(store.submit(request(4)), QueueFullError);
  EXPECT_EQ(store.list().size(), 3u);
}

TEST(JobStore, RecoveryAfterACrash) {
  TempDir dir("jobs");
  std::string running, cancelling, done_kept, done_lost, queued;
  {
    JobStore store(dir.path(), {.max_queued = 10, .max_running = 10});
    done_kept = store.submit(request(1)).job.id;
    done_lost = store.submit(request(2)).job.id;
    running = store.submit(request(3)).job.id;
    cancelling = store.submit(request(4)).job.id;
    queued = store.submit(request(5)).job.id;
    for (int i = 0; i < 4; ++i) store.claim_next();
    testing::write_all(store.get(done_kept)->result_path, "kept");
    store.finish(done_kept);
    testing::write_all(store.get(done_lost)->result_path, "lost");
    store.finish(done_lost);
    fs::remove(store.get(done_lost)->result_path);
    store.update_progress(running, 0.4, 4, 40);
    store.cancel(cancelling);
    // The crashed writer's temporaries (TextureFileWriter's naming), and one of a job long gone.
    testing::write_all(store.get(running)->result_path + ".tmp-AbC123", "half");
    testing::write_all(store.get(cancelling)->result_path + ".tmp-XyZ789", "half");
    testing::write_all((dir.path() / "results" / "0000000000000000.exr.tmp-old").string(), "stray");
    // A cache of a load of the running job's earlier result (textures/TextureCache.h): stale once it is redone.
    testing::write_all(texture_cache_path(store.get(running)->result_path, 1, TextureStorage::kFull).string(), "stale");
    // The store is destroyed with jobs `running`: as after kill -9, nothing else happens.
  }
  JobStore store(dir.path(), {.max_queued = 10, .max_running = 10});
  const JobStore::Recovery r = store.recover();
  EXPECT_EQ(r.requeued, 1u);
  EXPECT_EQ(r.cancelled, 1u);
  EXPECT_EQ(r.failed, 1u);
  EXPECT_EQ(r.temporaries_removed, 4u);
  EXPECT_FALSE(fs::exists(texture_cache_path(store.get(running)->result_path, 1, TextureStorage::kFull)));
  EXPECT_TRUE(fs::exists(store.get(done_kept)->result_path));
  EXPECT_EQ(store.list().size(), 5u);  // nothing vanishes
  EXPECT_EQ(store.get(running)->state, JobState::queued);
  EXPECT_EQ(store.get(running)->progress, 0.0);
  EXPECT_EQ(store.get(running)->particles_done, 0u);
  EXPECT_EQ(store.get(cancelling)->state, JobState::cancelled);
  EXPECT_EQ(store.get(done_kept)->state, JobState::done);
  EXPECT_EQ(testing::read_all(store.get(done_kept)->result_path), "kept");
  EXPECT_EQ(store.get(done_lost)->state, JobState::failed);
  EXPECT_NE(store.get(done_lost)->error.find("was missing when the job queue was reopened"), std::string::npos);
  EXPECT_EQ(store.get(queued)->state, JobState::queued);
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir.path() / "results")) files.push_back(e.path().filename());
  EXPECT_EQ(files, std::vector<std::string>{done_kept + ".exr"});
  // The requeued job runs first again (it is older than `queued`).
  EXPECT_EQ(store.claim_next()->id, running);
}

// A child process killed with _exit in the middle of a transaction (and another right after a
// commit): the database opens, passes SQLite's integrity check and holds exactly the committed jobs.
TEST(JobStore, ProcessKilledInsideATransactionLeavesAConsistentDatabase) {
  TempDir dir("jobs");
  std::string committed;
  {
    JobStore store(dir.path());
    committed = store.submit(request(1)).job.id;
  }
  for (int variant = 0; variant < 2; ++variant) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      // Only C calls and _exit in the child: no gtest, no destructors.
      sqlite3* db = nullptr;
      if (sqlite3_open((dir.path() / "jobs.sqlite").c_str(), &db) != SQLITE_OK) ::_exit(3);
      sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
      sqlite3_exec(db, "UPDATE jobs SET state = 'running', progress = 0.5", nullptr, nullptr, nullptr);
      sqlite3_exec(db, "INSERT INTO jobs (id, key, scene, crop, params, state, result_path, created_ms)"
                       " VALUES ('deadbeefdeadbeef', 'k2', 's', 'all', 'p', 'queued', 'r', 1)",
                   nullptr, nullptr, nullptr);
      if (variant == 1) sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr);
      ::_exit(0);  // no ROLLBACK, no close: the journal is left as a crash leaves it
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status));
    ASSERT_EQ(WEXITSTATUS(status), 0);
    JobStore store(dir.path());
    {
      sqlite::Database d(store.database_path().string());
      sqlite::Statement check(d, "PRAGMA integrity_check");
      ASSERT_TRUE(check.step());
      EXPECT_EQ(check.text(0), "ok");
    }
    if (variant == 0) {
      EXPECT_EQ(store.list().size(), 1u);  // the uncommitted transaction is gone
      EXPECT_EQ(store.get(committed)->state, JobState::queued);
      EXPECT_EQ(store.get(committed)->progress, 0.0);
    } else {
      EXPECT_EQ(store.list().size(), 2u);  // the committed one is all there
      EXPECT_EQ(store.get(committed)->state, JobState::running);
      EXPECT_EQ(store.recover().requeued, 1u);
      EXPECT_EQ(store.get(committed)->state, JobState::queued);
      EXPECT_EQ(store.get("deadbeefdeadbeef")->state, JobState::queued);
    }
  }
}

}  // namespace
}  // namespace vicinity
