// LauncherBake: a BakeFunction that runs a job as a separate `vicinity bake --mpi` under a
// configured launcher (`mpirun -np 64 --hostfile hosts`), for bakes larger than the server's own
// node: the same command line a user would type, so the same file, byte for byte, as `vicinity
// bake` with the job's settings. Progress comes from rank 0's `--progress-lines` on the
// child's stdout; a cancel sends SIGTERM to the launcher's process group (the file is written
// atomically, so a stopped bake leaves nothing); a failure is the child's last stderr line.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "bake/BakeSettings.h"
#include "jobs/JobRunner.h"
#include "scene/Crop.h"
#include "scene/LoadOptions.h"

namespace vicinity {

// How to find a job's scene on the command line: its file and the options it was loaded with.
struct SceneSource {
  std::string path;
  LoadOptions options;
  std::optional<std::size_t> step;  // a series' step: `path` is the series (passed on as --step K)
};

struct LauncherConfig {
  std::vector<std::string> launcher;  // e.g. {"mpirun", "-np", "4"}; empty: run vicinity directly
  std::string vicinity;               // the vicinity executable the ranks run
  // The scene of a job; throws InputError for one the server no longer has.
  std::function<SceneSource(const std::string& scene)> scene_source;
  // geometry_hash() of the scene now, to refuse a job submitted for other geometry (as
  // registry_bake_function does); empty: not checked.
  std::function<std::uint64_t(const std::string& scene)> geometry_hash;
};

// `vicinity bake` options that reproduce `settings`, `crop` and the load `options` exactly
// (floats printed so they read back bit for bit).
std::vector<std::string> bake_arguments(const BakeSettings& settings, const Crop& crop, const LoadOptions& options);

// Splits a launcher command line at spaces ("mpirun -np 4" -> 3 words; no quoting).
std::vector<std::string> split_command(const std::string& command);

BakeFunction launcher_bake_function(LauncherConfig config);

}  // namespace vicinity
