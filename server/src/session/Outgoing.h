// Outgoing: what one finished render hands to a session's socket: one or two serialized
// ServerMessages (a Frame and its EdgeOverlay, an EdgeOverlay alone, or an Error), written to
// the WebSocket as fragments of at most kFragmentBytes, one fragment per writable callback, so
// libwebsockets never buffers a whole frame. Plain data with no lws dependency; the service
// thread owns the write position once writing has started.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vicinity::session {

inline constexpr std::size_t kFragmentBytes = 64 * 1024;

struct Outgoing {
  std::vector<std::string> messages;  // serialized ServerMessages, sent in order
  bool is_frame = false;              // counts as a frame in the metrics (not only an overlay)
  // When the camera this frame is the first to show was received: the motion-to-photon
  // histogram gets the time to its last fragment. Unset for overlays and refinements.
  std::optional<std::chrono::steady_clock::time_point> camera_received;
  std::size_t message = 0;            // the message being written
  std::size_t offset = 0;             // bytes of it already handed to lws

  bool done() const { return message >= messages.size(); }
  std::size_t bytes() const {
    std::size_t n = 0;
    for (const std::string& m : messages) n += m.size();
    return n;
  }

  // The next fragment of the current message: its bytes, whether it is the first fragment of the
  // message (LWS_WRITE_BINARY rather than CONTINUATION) and whether it is the last (FIN).
  struct Fragment {
    const char* data;
    std::size_t size;
    bool first, last;
  };
  Fragment next() const {
    const std::string& m = messages[message];
    const std::size_t size = std::min(kFragmentBytes, m.size() - offset);
    return {m.data() + offset, size, offset == 0, offset + size == m.size()};
  }
  // The fragment returned by next() was handed to lws.
  void advance(const Fragment& f) {
    offset += f.size;
    if (f.last) ++message, offset = 0;
  }
};

}  // namespace vicinity::session
