// RenderScheduler: the render worker pool. Tasks (one session's render, or its overlay) are
// enqueued into a TBB task_arena with no slot reserved for the caller, so the libwebsockets
// service thread that submits them never joins the arena and never renders; Renderer::render
// parallelises inside the task over the same arena's threads. submit() never blocks.
#pragma once

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>

namespace vicinity::session {

class RenderScheduler {
 public:
  // threads <= 0: one per core.
  explicit RenderScheduler(int threads);
  ~RenderScheduler();  // waits for the tasks in flight
  RenderScheduler(const RenderScheduler&) = delete;
  RenderScheduler& operator=(const RenderScheduler&) = delete;

  // Any thread. The task must not throw.
  void submit(std::function<void()> task);
  // Blocks until every submitted task has finished.
  void wait();
  int threads() const { return threads_; }
  // Tasks submitted and not finished (queued or rendering); any thread.
  int depth();
  // Tasks submitted and not started yet: a long render leaves helpers to them (render/TileDealer.h).
  const std::atomic<int>& queued() const { return queued_; }

 private:
  int threads_;
  // TBB's default market has one worker fewer than cores (it counts on a joining caller); this
  // pool's callers never join, so it allows one more, or a 2-core server would render on one.
  std::unique_ptr<tbb::global_control> parallelism_;
  tbb::task_arena arena_;
  std::mutex mutex_;
  std::condition_variable idle_;
  int running_ = 0;
  std::atomic<int> queued_{0};
};

}  // namespace vicinity::session
