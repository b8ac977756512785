// RenderStop: when a render in progress gives up. A server's render of a degenerate scene can
// take minutes; the session that asked for it may have moved on (a new crop, scene or viewport),
// closed, or the server may be shutting down, and no frame may hold a worker past its deadline.
// Renderer checks the stop once per 16x16 tile (a flag load and a clock read, nothing per ray),
// skips the remaining tiles and throws RenderStopped; the Renderer stays usable for the next frame.
// It also says when a long frame should share its workers with other waiting renders.
#pragma once

#include <atomic>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>

namespace vicinity {

struct RenderStop {
  const std::atomic<bool>* cancel = nullptr;  // set (any thread): stop; null: never cancelled
  std::optional<std::chrono::steady_clock::time_point> deadline;  // none: no time limit
  double deadline_ms = 0;  // the limit as configured, for the message
  // Other renders waiting for a worker (the server's scheduler; null: none ever). Once the frame
  // has run share_after, helpers leave it for them (render/TileDealer.h).
  const std::atomic<int>* others_waiting = nullptr;
  std::chrono::steady_clock::duration share_after = std::chrono::milliseconds(100);

  bool requested() const {
    return (cancel && cancel->load(std::memory_order_relaxed)) || (deadline && std::chrono::steady_clock::now() >= *deadline);
  }
};

class RenderStopped : public std::runtime_error {
 public:
  enum class Reason { cancelled, deadline };
  RenderStopped(Reason reason, const std::string& message) : std::runtime_error(message), reason_(reason) {}
  Reason reason() const { return reason_; }

 private:
  Reason reason_;
};

}  // namespace vicinity
