#include "trace/EmbreeDevice.h"

#include <stdexcept>

namespace vicinity {

EmbreeDevice::EmbreeDevice(const std::string& config) {
  device_ = rtcNewDevice(config.empty() ? nullptr : config.c_str());
  if (!device_) throw std::runtime_error("cannot create the Embree device (error " + std::to_string(rtcGetDeviceError(nullptr)) + ")");
  rtcSetDeviceErrorFunction(device_, &EmbreeDevice::on_error, this);
  rtcSetDeviceMemoryMonitorFunction(device_, &EmbreeDevice::on_memory, this);
}

EmbreeDevice::~EmbreeDevice() { rtcReleaseDevice(device_); }

void EmbreeDevice::on_error(void* self, RTCError code, const char* message) {
  auto* device = static_cast<EmbreeDevice*>(self);
  std::string text = "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (message ? message : "");
  const std::lock_guard lock(device->error_mutex_);
  device->pending_errors_.try_emplace(std::this_thread::get_id(), std::move(text));  // the first is kept
}

bool EmbreeDevice::on_memory(void* self, ssize_t bytes, bool /*post*/) {
  static_cast<EmbreeDevice*>(self)->allocated_.fetch_add(bytes, std::memory_order_relaxed);
  return true;  // never refuse: out-of-memory surfaces as an Embree error
}

void EmbreeDevice::check(const char* what) {
  std::string message;
  {
    const std::lock_guard lock(error_mutex_);
    const auto it = pending_errors_.find(std::this_thread::get_id());
    if (it == pending_errors_.end()) return;
    message = std::string(what) + ": " + it->second;
    pending_errors_.erase(it);
  }
  throw std::runtime_error(message);
}

}  // namespace vicinity
