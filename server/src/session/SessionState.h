// SessionState: the scheduling state of one session, apart from libwebsockets and the renderer so
// that it can be tested alone: the work pending (newest request wins), whether a render is in
// flight, and the one Outgoing slot between the renderer and the socket.
//
// Rules (docs/SERVER.md, "Backpressure"):
//   - requests coalesce: only the newest pending state is ever rendered; a request that arrives
//     while another is pending supersedes it (counted as coalesced);
//   - at most one render in flight;
//   - at most one Outgoing waiting for the socket: a render that finishes while an unsent one
//     waits replaces it (newest wins, counted as dropped); one whose writing has begun is never
//     replaced;
//   - a render starts only when the previous output has been handed to lws completely, so a
//     client that does not read stops costing CPU and holds at most one encoded frame.
// Not thread-safe: Session guards it with its mutex (service thread and one render worker).
#pragma once

#include <cstdint>
#include <optional>

#include "session/Outgoing.h"

namespace vicinity::session {

// What a change needs: ordered, a frame includes a fresh overlay.
enum class Work : std::uint8_t { none = 0, edges = 1, frame = 2 };

struct SessionCounters {
  std::uint64_t requests = 0;
  std::uint64_t coalesced = 0;  // requests superseded before they were rendered
  std::uint64_t dropped = 0;    // finished outputs replaced before any byte was sent
  std::uint64_t started = 0;    // renders started
  std::uint64_t sent = 0;       // outputs completely handed to lws
};

class SessionState {
 public:
  // A change arrived; merges with what is pending (the larger work wins).
  void request(Work work);
  // Pending work, none in flight, and the previous output completely handed to lws.
  bool can_start() const { return pending_ != Work::none && !in_flight_ && !outgoing_; }
  // Takes the pending work and marks a render in flight. Requires pending work and none in
  // flight; the server only calls it when can_start() (the backpressure rule) also holds.
  Work start();
  // The render finished with this output (or none, e.g. a failed render that reported nothing).
  void finish(std::optional<Outgoing> output);

  // The output waiting for (or being written to) the socket; null when none.
  Outgoing* outgoing() { return outgoing_ ? &*outgoing_ : nullptr; }
  bool has_output() const { return outgoing_.has_value(); }
  // Its first fragment is about to be written: from now on it is never replaced.
  void begin_writing() { writing_ = true; }
  // Its last fragment was handed to lws: the slot is free.
  void sent();

  Work pending() const { return pending_; }
  bool in_flight() const { return in_flight_; }
  const SessionCounters& counters() const { return counters_; }

 private:
  Work pending_ = Work::none;
  bool in_flight_ = false;
  bool writing_ = false;
  std::optional<Outgoing> outgoing_;
  SessionCounters counters_;
};

}  // namespace vicinity::session
