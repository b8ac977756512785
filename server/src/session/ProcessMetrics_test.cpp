#include "session/ProcessMetrics.h"

#include <gtest/gtest.h>

#include <vector>

namespace vicinity::session {
namespace {

// A real /proc/<pid>/stat line, with a command name holding a space and a ')'.
constexpr char kStat[] =
    "4242 (vicinity (x) y) S 1 4242 4242 0 -1 4194560 12000 0 3 0 250 75 0 0 20 0 9 0 123456 900000000 50000 "
    "18446744073709551615 1 1 0 0 0 0 0 4096 0 0 0 0 17 1 0 0 0 0 0\n";
constexpr char kStatus[] = "Name:\tvicinity\nVmPeak:\t  900000 kB\nVmHWM:\t  204800 kB\nVmRSS:\t  102400 kB\nThreads:\t9\n";

TEST(ProcessMetrics, ParsesCpuTicksAndResidentMemory) {
  const auto s = parse_process_sample(kStat, kStatus, 100);
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->cpu_seconds, 3.25);  // (250 + 75) ticks at 100 per second
  EXPECT_EQ(s->resident_bytes, 102400u * 1024);
  EXPECT_EQ(s->peak_resident_bytes, 204800u * 1024);
}

TEST(ProcessMetrics, MissingFieldsGiveNothing) {
  EXPECT_FALSE(parse_process_sample("4242 (vicinity) S 1 2", kStatus, 100));
  EXPECT_FALSE(parse_process_sample(kStat, "Name:\tvicinity\nVmHWM:\t 1 kB\n", 100));
  EXPECT_FALSE(parse_process_sample("no parenthesis", kStatus, 100));
  EXPECT_FALSE(parse_process_sample(kStat, kStatus, 0));
  EXPECT_EQ(process_metrics_text(std::nullopt), "");
}

TEST(ProcessMetrics, ThisProcessIsReadAndGrowsWithWork) {
  const auto before = read_process_sample();
  ASSERT_TRUE(before);
  // Touch 64 MiB and spin: RSS and CPU time must both show it.
  std::vector<char> block(64u << 20, 1);
  volatile std::uint64_t sum = 0;
  for (int round = 0; round < 40; ++round)
    for (std::size_t i = 0; i < block.size(); i += 64) sum = sum + static_cast<std::uint64_t>(block[i] + round);
  const auto after = read_process_sample();
  ASSERT_TRUE(after);
  EXPECT_GE(after->resident_bytes, before->resident_bytes + (48u << 20));
  EXPECT_GE(after->peak_resident_bytes, after->resident_bytes);
  EXPECT_GT(after->cpu_seconds, before->cpu_seconds);
  const std::string text = process_metrics_text(after);
  EXPECT_NE(text.find("# TYPE process_cpu_seconds_total counter\nprocess_cpu_seconds_total "), std::string::npos);
  EXPECT_NE(text.find("process_resident_memory_bytes " + std::to_string(after->resident_bytes) + "\n"), std::string::npos);
}

}  // namespace
}  // namespace vicinity::session
