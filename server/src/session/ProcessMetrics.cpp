#include "session/ProcessMetrics.h"

#include <unistd.h>

#include <charconv>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace vicinity::session {

namespace {

std::optional<std::uint64_t> kib_field(std::string_view status, std::string_view key) {
  std::size_t at = 0;
  while (at < status.size()) {
    const std::size_t end = std::min(status.find('\n', at), status.size());
    const std::string_view line = status.substr(at, end - at);
    at = end + 1;
    if (line.substr(0, key.size()) != key || line.size() <= key.size() || line[key.size()] != ':') continue;
    std::size_t digits = line.find_first_of("0123456789", key.size());
    if (digits == std::string_view::npos) return std::nullopt;
    std::uint64_t kib = 0;
    const auto [ptr, ec] = std::from_chars(line.data() + digits, line.data() + line.size(), kib);
    if (ec != std::errc()) return std::nullopt;
    return kib * 1024;
  }
  return std::nullopt;
}

std::string slurp(const char* path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

std::optional<ProcessSample> parse_process_sample(std::string_view stat, std::string_view status, long ticks_per_second) {
  if (ticks_per_second <= 0) return std::nullopt;
  // The command name (field 2) is in parentheses and may itself hold spaces or ')': the fields
  // after the last ')' are "state ppid ..." with utime and stime the 12th and 13th of them.
  const std::size_t close = stat.rfind(')');
  if (close == std::string_view::npos) return std::nullopt;
  std::istringstream fields{std::string(stat.substr(close + 1))};
  std::string field;
  std::uint64_t utime = 0, stime = 0;
  for (int i = 1; i <= 13; ++i) {
    if (!(fields >> field)) return std::nullopt;
    if (i >= 12) {
      std::uint64_t ticks = 0;
      const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), ticks);
      if (ec != std::errc() || ptr != field.data() + field.size()) return std::nullopt;
      (i == 12 ? utime : stime) = ticks;
    }
  }
  const auto rss = kib_field(status, "VmRSS");
  const auto hwm = kib_field(status, "VmHWM");
  if (!rss || !hwm) return std::nullopt;
  return ProcessSample{static_cast<double>(utime + stime) / static_cast<double>(ticks_per_second), *rss, *hwm};
}

std::optional<ProcessSample> read_process_sample() {
  return parse_process_sample(slurp("/proc/self/stat"), slurp("/proc/self/status"), sysconf(_SC_CLK_TCK));
}

std::string process_metrics_text(const std::optional<ProcessSample>& sample) {
  if (!sample) return {};
  return "# HELP process_cpu_seconds_total User and system CPU time of the server process.\n"
         "# TYPE process_cpu_seconds_total counter\n"
         "process_cpu_seconds_total " + number(sample->cpu_seconds) + "\n"
         "# HELP process_resident_memory_bytes Resident memory of the server process.\n"
         "# TYPE process_resident_memory_bytes gauge\n"
         "process_resident_memory_bytes " + std::to_string(sample->resident_bytes) + "\n"
         "# HELP vicinity_peak_resident_memory_bytes Highest resident memory since the server started (VmHWM).\n"
         "# TYPE vicinity_peak_resident_memory_bytes gauge\n"
         "vicinity_peak_resident_memory_bytes " + std::to_string(sample->peak_resident_bytes) + "\n";
}

}  // namespace vicinity::session
