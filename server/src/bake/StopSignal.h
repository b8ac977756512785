// StopSignal: the flags that end a bake early (a cancel, a shutdown, a newer request of a view),
// as ParticleBaker reads them between texels. A particle at the largest settings (64 x 64 texels
// of 65536 rays) is 2.7e8 rays, a minute on one core, so a check between particles alone let a
// cancel or a server's shutdown wait that long.
#pragma once

#include <array>
#include <atomic>

namespace vicinity {

struct StopSignal {
  std::array<const std::atomic<bool>*, 3> flags{};  // null entries are never raised

  bool raised() const {
    for (const std::atomic<bool>* flag : flags)
      if (flag && flag->load(std::memory_order_relaxed)) return true;
    return false;
  }
};

}  // namespace vicinity
