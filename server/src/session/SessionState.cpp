#include "session/SessionState.h"

#include <algorithm>

#include "base/Check.h"

namespace vicinity::session {

void SessionState::request(Work work) {
  if (work == Work::none) return;
  ++counters_.requests;
  if (pending_ != Work::none) ++counters_.coalesced;
  pending_ = std::max(pending_, work);
}

Work SessionState::start() {
  VICINITY_CHECK(pending_ != Work::none && !in_flight_);
  const Work work = pending_;
  pending_ = Work::none;
  in_flight_ = true;
  ++counters_.started;
  return work;
}

void SessionState::finish(std::optional<Outgoing> output) {
  VICINITY_CHECK(in_flight_);
  in_flight_ = false;
  if (!output) return;
  if (outgoing_) {
    ++counters_.dropped;
    if (writing_) return;  // never cut a message in half: the newer output is the one lost
  }
  outgoing_ = std::move(output);
  writing_ = false;
}

void SessionState::sent() {
  VICINITY_CHECK(outgoing_.has_value());
  outgoing_.reset();
  writing_ = false;
  ++counters_.sent;
}

}  // namespace vicinity::session
