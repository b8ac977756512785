#include "session/Metrics.h"

#include <cmath>
#include <cstdio>

namespace vicinity::session {

namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string metric(const char* name, const char* type, const char* help, const std::string& value) {
  return std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " " + type + "\n" + name + " " + value + "\n";
}

}  // namespace

void Histogram::observe_ms(double ms) {
  if (!(ms >= 0)) ms = 0;
  const double s = ms / 1000.0;
  std::size_t i = 0;
  while (i < kBounds.size() && s > kBounds[i]) ++i;
  counts_[i].fetch_add(1, std::memory_order_relaxed);
  sum_ns_.fetch_add(static_cast<std::uint64_t>(std::llround(ms * 1e6)), std::memory_order_relaxed);
}

std::string Histogram::text(const std::string& name, const std::string& help) const {
  std::string out = "# HELP " + name + " " + help + "\n# TYPE " + name + " histogram\n";
  std::uint64_t cumulative = 0;
  for (std::size_t i = 0; i <= kBounds.size(); ++i) {
    cumulative += counts_[i].load(std::memory_order_relaxed);
    out += name + "_bucket{le=\"" + (i < kBounds.size() ? number(kBounds[i]) : std::string("+Inf")) + "\"} " +
           std::to_string(cumulative) + "\n";
  }
  out += name + "_sum " + number(static_cast<double>(sum_ns_.load(std::memory_order_relaxed)) * 1e-9) + "\n";
  out += name + "_count " + std::to_string(cumulative) + "\n";
  return out;
}

std::string Metrics::text() const {
  const auto u = [](const std::atomic<std::uint64_t>& a) { return std::to_string(a.load(std::memory_order_relaxed)); };
  std::string out;
  const std::string open = std::to_string(sessions.load(std::memory_order_relaxed));
  out += metric("vicinity_sessions", "gauge", "Open WebSocket sessions.", open);
  out += metric("vicinity_sessions_total", "counter", "WebSocket sessions accepted.", u(sessions_total));
  out += metric("vicinity_frames_sent_total", "counter", "Frames completely handed to the socket.", u(frames_sent));
  out += metric("vicinity_overlays_sent_total", "counter", "Edge overlays sent without a frame.", u(overlays_sent));
  out += metric("vicinity_frames_dropped_total", "counter", "Encoded frames replaced by a newer one before sending.",
                u(frames_dropped));
  out += metric("vicinity_requests_coalesced_total", "counter", "Pending changes superseded before rendering.",
                u(requests_coalesced));
  out += metric("vicinity_bytes_sent_total", "counter", "WebSocket payload bytes handed to the socket.", u(bytes_sent));
  out += metric("vicinity_messages_received_total", "counter", "Client messages received.", u(messages_received));
  out += metric("vicinity_errors_sent_total", "counter", "Error messages sent to clients.", u(errors_sent));
  out += metric("vicinity_renders_stopped_total", "counter",
                "Renders stopped before their frame: superseded by a new crop, scene or viewport, closed, or past the frame deadline.",
                u(renders_stopped));
  out += render_ms.text("vicinity_render_seconds", "Renderer time per frame (trace, shade, edges).");
  out += encode_ms.text("vicinity_encode_seconds", "Codec time per frame (zstd or JPEG, and the overlay).");
  out += motion_to_photon_ms.text("vicinity_motion_to_photon_seconds",
                                  "Camera message received to the last fragment of its first frame sent.");
  return out;
}

}  // namespace vicinity::session
