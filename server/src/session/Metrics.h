// Metrics: the server's counters and time histograms, and their Prometheus text exposition
// (format 0.0.4) for GET /metrics. Updated with relaxed atomics from the service thread (bytes,
// frames sent, motion-to-photon) and render workers (render and encode times); read by the
// service thread. Gauges read at scrape time (queue depth, per-session frames, process CPU and
// RSS) are in SessionFrames.h and ProcessMetrics.h.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

namespace vicinity::session {

class Histogram {
 public:
  // Upper bounds in seconds (Prometheus' base unit), then +Inf.
  static constexpr std::array<double, 12> kBounds = {0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5};

  void observe_ms(double ms);
  // The `_bucket`, `_sum` and `_count` lines of metric `name`.
  std::string text(const std::string& name, const std::string& help) const;

 private:
  std::array<std::atomic<std::uint64_t>, kBounds.size() + 1> counts_{};  // cumulative on output only
  std::atomic<std::uint64_t> sum_ns_{0};
};

struct Metrics {
  std::atomic<std::int64_t> sessions{0};
  std::atomic<std::uint64_t> sessions_total{0};
  std::atomic<std::uint64_t> frames_sent{0};
  std::atomic<std::uint64_t> overlays_sent{0};
  std::atomic<std::uint64_t> frames_dropped{0};
  std::atomic<std::uint64_t> requests_coalesced{0};
  std::atomic<std::uint64_t> bytes_sent{0};
  std::atomic<std::uint64_t> messages_received{0};
  std::atomic<std::uint64_t> errors_sent{0};
  std::atomic<std::uint64_t> renders_stopped{0};  // cancelled (superseded, closed) or past the frame deadline
  Histogram render_ms, encode_ms;
  // Camera message received to the last fragment of the first frame showing it handed to lws
  // (refinements of a camera already shown are not counted again).
  Histogram motion_to_photon_ms;

  std::string text() const;
};

}  // namespace vicinity::session
