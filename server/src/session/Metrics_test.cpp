#include "session/Metrics.h"

#include <gtest/gtest.h>

#include <sstream>

namespace vicinity::session {
namespace {

TEST(Metrics, PrometheusTextFormat) {
  Metrics m;
  m.sessions = 2;
  m.frames_sent = 5;
  m.bytes_sent = 1234;
  m.render_ms.observe_ms(3);    // 0.003 s: in le=0.005 and above
  m.render_ms.observe_ms(700);  // 0.7 s: in le=1
  const std::string text = m.text();
  EXPECT_NE(text.find("# TYPE vicinity_sessions gauge\nvicinity_sessions 2\n"), std::string::npos);
  EXPECT_NE(text.find("vicinity_frames_sent_total 5\n"), std::string::npos);
  EXPECT_NE(text.find("vicinity_bytes_sent_total 1234\n"), std::string::npos);
  EXPECT_NE(text.find("# TYPE vicinity_render_seconds histogram\n"), std::string::npos);
  EXPECT_NE(text.find("vicinity_render_seconds_bucket{le=\"0.002\"} 0\n"), std::string::npos);
  EXPECT_NE(text.find("vicinity_render_seconds_bucket{le=\"0.005\"} 1\n"), std::string::npos);
  EXPECT_NE(text.find("vicinity_render_seconds_bucket{le=\"1\"} 2\n"), std::string::npos);
  EXPECT_NE(text.find("vicinity_render_seconds_bucket{le=\"+Inf\"} 2\n"), std::string::npos);
  EXPECT_NE(text.find("vicinity_render_seconds_count 2\n"), std::string::npos);
  EXPECT_NE(text.find("vicinity_render_seconds_sum 0.703\n"), std::string::npos);
  EXPECT_NE(text.find("# TYPE vicinity_motion_to_photon_seconds histogram\n"), std::string::npos);
  EXPECT_NE(text.find("vicinity_motion_to_photon_seconds_count 0\n"), std::string::npos);
  // Every line is a comment or "name[{labels}] value".
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind("# ", 0) == 0) continue;
    const std::size_t space = line.rfind(' ');
    ASSERT_NE(space, std::string::npos) << line;
    EXPECT_NO_THROW((void)std::stod(line.substr(space + 1))) << line;
    EXPECT_EQ(line.rfind("vicinity_", 0), 0u) << line;
  }
}

}  // namespace
}  // namespace vicinity::session
