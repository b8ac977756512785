// SessionFrames: how evenly the open sessions are served, computed at scrape time from each
// session's frame count and age: a Prometheus summary of frames per session and a fairness
// gauge, the lowest frame rate over the mean (1 when every session gets the same rate). A load
// test reads them beside its own per-user fps (tests/load/). Plain functions of their input.
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace vicinity::session {

struct SessionFrameSample {
  std::uint64_t frames = 0;  // frames completely handed to the socket
  double seconds_open = 0;
};

// Sessions younger than this are left out of the fairness gauge: a rate over a fraction of a
// second says nothing yet.
inline constexpr double kFairnessMinSeconds = 1.0;

// min/mean of frames per second over sessions open at least kFairnessMinSeconds that have sent
// a frame; NaN when there are none.
double session_fairness(std::span<const SessionFrameSample> sessions);

// vicinity_session_frames (summary: quantiles 0, 0.5 and 1 of frames per open session, _sum,
// _count) and vicinity_session_fps_fairness (gauge).
std::string session_frames_text(std::span<const SessionFrameSample> sessions);

}  // namespace vicinity::session
