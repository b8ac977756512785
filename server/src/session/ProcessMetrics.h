// ProcessMetrics: the server process's CPU time and resident memory, read from /proc/self at
// scrape time and exposed under Prometheus' standard process_* names, so a load test sees the
// server's own cost beside its latency (tests/load/). Linux only; elsewhere the figures are
// absent rather than wrong.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace vicinity::session {

struct ProcessSample {
  double cpu_seconds = 0;               // user + system, all threads
  std::uint64_t resident_bytes = 0;     // VmRSS
  std::uint64_t peak_resident_bytes = 0;  // VmHWM: the high-water mark since the process started
};

// From the text of /proc/<pid>/stat (utime and stime, in clock ticks) and /proc/<pid>/status
// (VmRSS and VmHWM, in kB). nullopt when either does not have the expected fields.
std::optional<ProcessSample> parse_process_sample(std::string_view stat, std::string_view status, long ticks_per_second);

// This process now; nullopt when /proc cannot be read.
std::optional<ProcessSample> read_process_sample();

// The exposition lines: process_cpu_seconds_total, process_resident_memory_bytes and
// vicinity_peak_resident_memory_bytes; empty for nullopt.
std::string process_metrics_text(const std::optional<ProcessSample>& sample);

}  // namespace vicinity::session
