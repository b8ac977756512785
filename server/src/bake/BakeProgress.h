// BakeProgress: the counters of a bake in progress, shared by its threads and read by whoever
// reports on it (the CLI's progress line, the job runner, the live bake's status), and its
// cancel flag.
#pragma once

#include <atomic>
#include <cstdint>

namespace vicinity {

struct BakeProgress {
  std::atomic<std::uint64_t> particles_total{0};  // set by bake_to_file (bake/BakeToFile.h) before it starts
  std::atomic<std::uint64_t> particles_done{0};
  std::atomic<std::uint64_t> rays{0};
  std::atomic<std::uint64_t> inside_texels{0};
  std::atomic<std::uint64_t> culled_rays{0};             // answered by the neighbour test alone
  std::atomic<std::uint64_t> culling_disagreements{0};   // with verify_culling: culled but Embree says free
  std::atomic<std::uint64_t> hidden_particles{0};        // left out by the hidden-particle probe
  std::atomic<std::uint64_t> light_rays{0};              // baked light: shadow rays (not in `rays`)
  std::atomic<std::uint64_t> light_culled_rays{0};       // of those, answered by the neighbour test
  std::atomic<bool> cancel{false};  // set by anyone; the bake stops between texels (bake/StopSignal.h)
};

}  // namespace vicinity
