// JobRunner: runs a JobStore's queued jobs in the background, at most `concurrent_jobs` at a time,
// on a TBB arena of its own with low priority (below interactive rendering, which runs on normal
// priority arenas), writing progress to the store a few times per second and honouring cancels.
#pragma once

#include <tbb/task_arena.h>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "bake/Baker.h"
#include "jobs/JobStore.h"
#include "textures/LoadTextures.h"
#include "trace/SphereBvh.h"

namespace vicinity {

// Bakes one job into `output_path` (atomically: nothing may appear there unless it succeeds), on
// the caller's TBB arena, updating `progress` (particles_total first) and stopping soon after
// progress.cancel is set. Throws InputError (or anything) to fail the job with its message.
// Called on a runner thread; several at once when concurrent_jobs > 1.
using BakeFunction = std::function<BakeResult(const Job& job, BakeProgress& progress, const std::string& output_path)>;

// Where jobs find their geometry: the server's scene catalog and its crop BVH caches. The bake
// holds the BVH until it returns. Throws InputError for an unknown scene (the job then fails
// with that message). Called on runner threads, inside the runner's arena.
class SceneRegistry {
 public:
  virtual ~SceneRegistry() = default;
  virtual std::shared_ptr<const SphereBvh> bvh(const std::string& scene, const Crop& crop) = 0;
  // geometry_hash() of the scene as it is now (a job whose key has another was submitted for
  // other geometry: a file changed between a submission and a restart). Throws as bvh() does.
  virtual std::uint64_t geometry_hash(const std::string& scene) = 0;
};

// The default BakeFunction: parses the job's params and crop, checks the scene still has the
// geometry the job was submitted for (else the job fails saying so), asks `scenes` for the BVH
// and calls bake_to_file(), the CLI's code path (same file, bit for bit, for the same parameters),
// then keeps the file's texture cache at `storage` (the one the server's sessions load).
// `scenes` must outlive the function.
BakeFunction registry_bake_function(SceneRegistry& scenes, TextureStorage storage = kDefaultTextureStorage);

// Throws InputError when the job's key was made for another geometry hash than `scene_hash`.
void check_geometry(const Job& job, std::uint64_t scene_hash);

struct JobRunnerConfig {
  int concurrent_jobs = 1;                               // jobs baked at once (the store's max_running also applies)
  int threads = tbb::task_arena::automatic;              // of the runner's low-priority arena
  std::chrono::milliseconds progress_interval{250};      // store writes and cancel checks per running job
  std::chrono::milliseconds idle_poll{500};              // how often idle workers look for jobs without wake()
};

class JobRunner {
 public:
  // Starts the workers at once. The store must outlive the runner; call store.recover() first.
  JobRunner(JobStore& store, BakeFunction bake, JobRunnerConfig config = {});
  // Stops: running bakes are cancelled and their jobs go back to queued (or to cancelled when a
  // cancel was requested), so the next start runs them again.
  ~JobRunner();
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  void wake();  // a job was submitted: look now rather than at the next idle poll. Any thread.

 private:
  void work();
  void run_one(const Job& job);

  JobStore& store_;
  BakeFunction bake_;
  JobRunnerConfig config_;
  tbb::task_arena arena_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::uint64_t wakes_ = 0;
  std::vector<std::thread> workers_;
};

}  // namespace vicinity
