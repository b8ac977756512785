// bench_series DUMP [--repeat N]: opening a multi-step LAMMPS dump as a series (scene/Series.h),
// against plain reads of the same file in the same run. Prints one JSON object:
//   read_mb_per_s     pread of the whole file in 1 MiB blocks (the baseline: the page cache's speed)
//   index_mb_per_s    the first open: one streaming pass that lists the steps (no index kept)
//   index_vs_read     index_mb_per_s / read_mb_per_s (1.0: the scan costs no more than reading)
//   open_indexed_ms   an open that reads the kept index instead (state directory in /tmp)
//   seek_s            load_step(k) for the last step: seek to its offset, parse that step alone
//   first_block_s     load_scene() of the file (its first block: the same parse from offset 0)
//   seek_vs_first     seek_s / first_block_s (1.0: a step deep in the file costs what the first does)
// and the target projected to a 5 GB, 1000-step dump: the first open at this file's
// scan speed, and an indexed open scaled by the step count. Best of N (default 3), page cache warm.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "base/InputError.h"
#include "scene/Loader.h"
#include "scene/Series.h"

namespace {

double best_seconds(int repeat, const std::function<void()>& f) {
  double best = 1e300;
  for (int i = 0; i < repeat; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

std::uint64_t plain_read(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw vicinity::InputError(path + ": cannot open");
  std::vector<char> buffer(1u << 20);
  std::uint64_t total = 0, checksum = 0;
  for (;;) {
    const ssize_t n = ::pread(fd, buffer.data(), buffer.size(), static_cast<off_t>(total));
    if (n <= 0) break;
    total += static_cast<std::uint64_t>(n);
    checksum += static_cast<unsigned char>(buffer[static_cast<std::size_t>(n) - 1]);  // the read cannot be elided
  }
  ::close(fd);
  return total + (checksum == ~std::uint64_t{0} ? 1 : 0);  // uses the bytes read: the reads cannot be elided
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_series DUMP [--repeat N]\n");
    return 2;
  }
  const std::string path = argv[1];
  int repeat = 3;
  if (argc >= 4 && std::strcmp(argv[2], "--repeat") == 0) repeat = std::max(1, std::atoi(argv[3]));
  const std::filesystem::path state = std::filesystem::temp_directory_path() / ("bench-series-" + std::to_string(::getpid()));
  try {
    const double file_mb = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
    const double read_s = best_seconds(repeat, [&] { (void)plain_read(path); });

    vicinity::SeriesOptions no_index;
    no_index.keep_index = false;
    std::size_t steps = 0;
    const double index_s = best_seconds(repeat, [&] { steps = vicinity::SceneSeries(path, no_index).size(); });

    vicinity::SeriesOptions kept;
    kept.state_dir = state;
    { const vicinity::SceneSeries build(path, kept); }  // writes the index
    bool from_index = false;
    const double open_indexed_s = best_seconds(repeat, [&] {
      const vicinity::SceneSeries series(path, kept);
      from_index = series.open_report().from_index;
    });

    const vicinity::SceneSeries series(path, no_index);
    std::size_t particles = 0;
    const double seek_s = best_seconds(repeat, [&] { particles = series.load_step(steps - 1).scene.size(); });
    const double first_block_s = best_seconds(repeat, [&] { (void)vicinity::load_scene(path); });

    const double index_mb_s = file_mb / index_s, read_mb_s = file_mb / read_s;
    std::printf(
        "{\"file\": \"%s\", \"file_mb\": %.1f, \"steps\": %zu, \"particles_per_step\": %zu, \"read_mb_per_s\": %.0f, "
        "\"index_s\": %.3f, \"index_mb_per_s\": %.0f, \"index_vs_read\": %.2f, \"open_indexed_ms\": %.3f, \"from_index\": %s, "
        "\"seek_s\": %.3f, \"first_block_s\": %.3f, \"seek_vs_first\": %.2f, "
        "\"projected_5gb_first_open_s\": %.1f, \"projected_1000_steps_indexed_open_ms\": %.2f}\n",
        path.c_str(), file_mb, steps, particles, read_mb_s, index_s, index_mb_s, index_mb_s / read_mb_s, open_indexed_s * 1e3,
        from_index ? "true" : "false", seek_s, first_block_s, seek_s / first_block_s, 5000.0 / index_mb_s,
        open_indexed_s * 1e3 * 1000.0 / static_cast<double>(steps));
  } catch (const vicinity::InputError& e) {
    std::fprintf(stderr, "bench_series: %s\n", e.what());
    return 1;
  }
  std::error_code ignored;
  std::filesystem::remove_all(state, ignored);
  return 0;
}
