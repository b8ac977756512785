// EmbreeDevice: the process's one Embree device (RAII), owned by main and passed down.
// Embree reports errors through a callback; this is the one bridge from it to our error path:
// the callback records the error for the thread that made the failing call (Embree calls it on
// that thread, as its own error code is per thread), and check() (called after every group of
// Embree calls) throws the calling thread's error as std::runtime_error. Render workers, REST
// workers and the bake runner build BVHs on this one device at once, so one slot for all threads
// would let a check() throw another thread's error, or miss its own. It also counts the bytes Embree allocates, which is how BVH
// memory is measured.
#pragma once

#include <embree3/rtcore.h>

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>

namespace vicinity {

class EmbreeDevice {
 public:
  explicit EmbreeDevice(const std::string& config = "");
  ~EmbreeDevice();
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;

  RTCDevice handle() const { return device_; }
  // Throws std::runtime_error with the first error Embree reported to this thread since this
  // thread's last check; other threads' errors stay theirs.
  void check(const char* what);
  // Bytes Embree currently holds (BVHs, internal buffers); any thread.
  std::int64_t allocated_bytes() const { return allocated_.load(std::memory_order_relaxed); }

 private:
  static void on_error(void* self, RTCError code, const char* message);
  static bool on_memory(void* self, ssize_t bytes, bool post);

  RTCDevice device_ = nullptr;
  std::atomic<std::int64_t> allocated_{0};
  std::mutex error_mutex_;  // guards pending_errors_
  std::unordered_map<std::thread::id, std::string> pending_errors_;  // per thread: its first unchecked error
};

}  // namespace vicinity
