// EmbreeDevice: the process's one Embree device (RAII), owned by main and passed down.
// Embree reports errors through a callback; this is the one bridge from it to our error path:
// the callback records the error, and check() (called after every group of Embree calls)
// throws it as std::runtime_error. It also counts the bytes Embree allocates, which is how BVH
// memory is measured.
#pragma once

#include <embree3/rtcore.h>

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>

namespace vicinity {

class EmbreeDevice {
 public:
  explicit EmbreeDevice(const std::string& config = "");
  ~EmbreeDevice();
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;

  RTCDevice handle() const { return device_; }
  // Throws std::runtime_error with the first error Embree reported since the last check.
  void check(const char* what);
  // Bytes Embree currently holds (BVHs, internal buffers); any thread.
  std::int64_t allocated_bytes() const { return allocated_.load(std::memory_order_relaxed); }

 private:
  static void on_error(void* self, RTCError code, const char* message);
  static bool on_memory(void* self, ssize_t bytes, bool post);

  RTCDevice device_ = nullptr;
  std::atomic<std::int64_t> allocated_{0};
  std::mutex error_mutex_;
  std::string pending_error_;
};

}  // namespace vicinity
