#include "session/SessionFrames.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace vicinity::session {

namespace {

std::string number(double v) {
  if (std::isnan(v)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

double session_fairness(std::span<const SessionFrameSample> sessions) {
  double lowest = std::numeric_limits<double>::infinity(), sum = 0;
  int counted = 0;
  for (const SessionFrameSample& s : sessions) {
    if (s.frames == 0 || s.seconds_open < kFairnessMinSeconds) continue;
    const double rate = static_cast<double>(s.frames) / s.seconds_open;
    lowest = std::min(lowest, rate);
    sum += rate;
    ++counted;
  }
  if (counted == 0) return std::numeric_limits<double>::quiet_NaN();
  return lowest / (sum / counted);
}

std::string session_frames_text(std::span<const SessionFrameSample> sessions) {
  std::vector<std::uint64_t> frames;
  frames.reserve(sessions.size());
  std::uint64_t sum = 0;
  for (const SessionFrameSample& s : sessions) {
    frames.push_back(s.frames);
    sum += s.frames;
  }
  std::sort(frames.begin(), frames.end());
  // Nearest rank; NaN quantiles for no sessions, as Prometheus' own summaries report them.
  const auto quantile = [&](double q) {
    if (frames.empty()) return std::numeric_limits<double>::quiet_NaN();
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(frames.size())));
    return static_cast<double>(frames[std::max<std::size_t>(rank, 1) - 1]);
  };
  std::string out =
      "# HELP vicinity_session_frames Frames sent to each open session so far.\n"
      "# TYPE vicinity_session_frames summary\n";
  for (const double q : {0.0, 0.5, 1.0})
    out += "vicinity_session_frames{quantile=\"" + number(q) + "\"} " + number(quantile(q)) + "\n";
  out += "vicinity_session_frames_sum " + std::to_string(sum) + "\n";
  out += "vicinity_session_frames_count " + std::to_string(frames.size()) + "\n";
  out += "# HELP vicinity_session_fps_fairness Lowest frame rate of an open session over the mean (sessions open >= 1 s "
         "with a frame).\n"
         "# TYPE vicinity_session_fps_fairness gauge\n"
         "vicinity_session_fps_fairness " + number(session_fairness(sessions)) + "\n";
  return out;
}

}  // namespace vicinity::session
