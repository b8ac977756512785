#include "session/SessionFrames.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace vicinity::session {
namespace {

TEST(SessionFrames, FairnessIsTheLowestRateOverTheMean) {
  // Rates 10, 20 and 30 frames/s: mean 20, lowest 10.
  const std::vector<SessionFrameSample> s = {{100, 10}, {40, 2}, {300, 10}};
  EXPECT_DOUBLE_EQ(session_fairness(s), 0.5);
  const std::vector<SessionFrameSample> even = {{50, 5}, {20, 2}};
  EXPECT_DOUBLE_EQ(session_fairness(even), 1.0);
}

TEST(SessionFrames, NewAndFramelessSessionsAreLeftOutOfFairness) {
  const std::vector<SessionFrameSample> s = {{100, 10}, {0, 30}, {1, 0.5}};
  EXPECT_DOUBLE_EQ(session_fairness(s), 1.0);
  EXPECT_TRUE(std::isnan(session_fairness(std::vector<SessionFrameSample>{})));
}

TEST(SessionFrames, SummaryQuantilesSumAndCount) {
  const std::vector<SessionFrameSample> s = {{7, 3}, {1, 3}, {4, 3}, {10, 3}};
  const std::string text = session_frames_text(s);
  EXPECT_NE(text.find("# TYPE vicinity_session_frames summary\n"), std::string::npos);
  EXPECT_NE(text.find("vicinity_session_frames{quantile=\"0\"} 1\n"), std::string::npos);
  EXPECT_NE(text.find("vicinity_session_frames{quantile=\"0.5\"} 4\n"), std::string::npos);
  EXPECT_NE(text.find("vicinity_session_frames{quantile=\"1\"} 10\n"), std::string::npos);
  EXPECT_NE(text.find("vicinity_session_frames_sum 22\n"), std::string::npos);
  EXPECT_NE(text.find("vicinity_session_frames_count 4\n"), std::string::npos);
  EXPECT_NE(text.find("vicinity_session_fps_fairness 0.181818182\n"), std::string::npos);  // 1/3 over 22/12
  const std::string none = session_frames_text(std::vector<SessionFrameSample>{});
  EXPECT_NE(none.find("vicinity_session_frames_count 0\n"), std::string::npos);
  EXPECT_NE(none.find("vicinity_session_fps_fairness NaN\n"), std::string::npos);
}

}  // namespace
}  // namespace vicinity::session
