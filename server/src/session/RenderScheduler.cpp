#include "session/RenderScheduler.h"

#include <thread>

namespace vicinity::session {

namespace {
int thread_count(int threads) {
  if (threads > 0) return threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}
}  // namespace

RenderScheduler::RenderScheduler(int threads)
    : threads_(thread_count(threads)),
      parallelism_(std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                         static_cast<std::size_t>(threads_) + 1)),
      arena_(threads_, 0) {}

RenderScheduler::~RenderScheduler() { wait(); }

void RenderScheduler::submit(std::function<void()> task) {
  {
    const std::lock_guard lock(mutex_);
    ++running_;
  }
  queued_.fetch_add(1);
  arena_.enqueue([this, task = std::move(task)] {
    queued_.fetch_sub(1);
    task();
    const std::lock_guard lock(mutex_);
    if (--running_ == 0) idle_.notify_all();
  });
}

int RenderScheduler::depth() {
  const std::lock_guard lock(mutex_);
  return running_;
}

void RenderScheduler::wait() {
  std::unique_lock lock(mutex_);
  idle_.wait(lock, [this] { return running_ == 0; });
}

}  // namespace vicinity::session
