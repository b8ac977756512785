// bench_load FILE [--repeat N]: loads FILE N times (default 3) in this fresh process and prints
// one JSON object: file size, best and median wall time, MB/s, the scene's in-memory size, and
// the process's peak RSS above its RSS before the first load (ru_maxrss is per process, which
// is why run_bench.sh starts one process per file).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "BenchMemory.h"
#include "base/InputError.h"
#include "scene/Loader.h"

namespace {

using vicinity::bench::current_rss_bytes;
using vicinity::bench::peak_rss_bytes;

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_load FILE [--repeat N]\n");
    return 2;
  }
  const std::string path = argv[1];
  int repeat = 3;
  if (argc >= 4 && std::strcmp(argv[2], "--repeat") == 0) repeat = std::max(1, std::atoi(argv[3]));

  const std::size_t rss_before = current_rss_bytes();
  std::vector<double> seconds;
  std::size_t scene_bytes = 0, particles = 0;
  try {
    for (int i = 0; i < repeat; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const vicinity::Scene scene = vicinity::load_scene(path);
      seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      scene_bytes = scene.memory_bytes();
      particles = scene.size();
    }
  } catch (const vicinity::InputError& e) {
    std::fprintf(stderr, "bench_load: %s\n", e.what());
    return 1;
  }
  std::sort(seconds.begin(), seconds.end());
  const double file_mb = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  const std::size_t peak = peak_rss_bytes();
  std::printf(
      "{\"file\": \"%s\", \"particles\": %zu, \"file_mb\": %.2f, \"best_s\": %.4f, \"median_s\": %.4f, "
      "\"mb_per_s\": %.1f, \"scene_mb\": %.2f, \"rss_before_mb\": %.2f, \"peak_rss_mb\": %.2f, "
      "\"peak_over_scene\": %.3f}\n",
      path.c_str(), particles, file_mb, seconds.front(), seconds[seconds.size() / 2], file_mb / seconds.front(),
      static_cast<double>(scene_bytes) / 1e6, static_cast<double>(rss_before) / 1e6, static_cast<double>(peak) / 1e6,
      static_cast<double>(peak - rss_before) / static_cast<double>(scene_bytes));
  return 0;
}
