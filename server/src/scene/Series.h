// SceneSeries: a scene that is a series of timesteps. Three sources:
//   a multi-step LAMMPS dump (every ITEM: TIMESTEP block) or multi-frame (extended) XYZ file;
//   a numbered series of files, as a glob pattern ("run/frame_*.ply") or a directory, in natural
//   order (frame_9 before frame_10), each file one step in any format load_scene() reads;
//   any other file: a series of one step.
// Opening lists the steps from the series' index (scene/SeriesIndex.h), built by one streaming
// pass over the headers (scene/StepScanner.h) when there is none or it is stale; load_step(k)
// then parses step k alone, through the format's own loader, from the step's byte offset.
//
// Identity: a step's ids are its "id" column (LAMMPS id, an id column in CSV or PLY), else its
// row order (ids empty); a later step's particle is matched to an earlier one by id. Counts may
// change between steps. Ids are checked unique within a step when it loads.
//
// Bad input never costs the good steps: a truncated last step, steps whose columns differ from
// the first step's, and timesteps out of order are reported in problems() (each naming file and
// line) and the rest of the series is listed. The truncated step is not listed; steps with other
// columns are left out; out-of-order timesteps are a warning only (steps keep file order). Files of
// one series in different formats are an InputError at open.
//
// Threads: every member may be called from any thread. load_step() runs concurrently with other
// load_step() calls and with refresh() (it parses without holding the lock); refresh() calls are
// serialised.
#pragma once

#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "scene/LoadOptions.h"
#include "scene/Scene.h"
#include "scene/SeriesIndex.h"

namespace vicinity {

struct SeriesOptions {
  LoadOptions load;                 // what each step is loaded with (format, radius, ...); timestep and step_start are ignored
  // Where the index is kept: empty, beside the source or in the user's cache (the CLI); the
  // server passes its state directory. keep_index = false: in memory only.
  std::filesystem::path state_dir;
  bool keep_index = true;
};

// How open() found the steps: from a kept index, or by a scan (and why).
struct SeriesOpenReport {
  bool from_index = false;
  double seconds = 0;               // listing the steps, index read or scan included
  std::string index_path;           // the index read or written; empty when none was kept
  std::string note;                 // e.g. "no index yet", "the index was stale: FILE changed", a write failure
};

struct LoadedStep {
  std::size_t index = 0;
  StepInfo info;
  std::string file;                 // where the step was read from
  Scene scene;
  std::vector<std::int64_t> ids;    // per particle, from the "id" column; empty: identity is row order
};

struct RefreshResult {
  std::size_t added = 0;            // new steps at the end of the list
  bool reindexed = false;           // the source changed other than by an append: listed again from scratch
  std::string error;                // why it was re-indexed ("FILE: shrank from A to B bytes ..."); empty if not
};

class SceneSeries {
 public:
  // Throws InputError for a source that names no readable step, or whose files mix formats.
  explicit SceneSeries(std::string source, SeriesOptions options = {});
  SceneSeries(const SceneSeries&) = delete;
  SceneSeries& operator=(const SceneSeries&) = delete;

  const std::string& source() const { return source_; }
  Format format() const;
  std::size_t size() const;
  StepInfo step(std::size_t k) const;  // k < size()
  std::vector<StepInfo> steps() const;  // a snapshot
  std::string file_of(const StepInfo& step) const;
  std::vector<std::string> problems() const;  // the index's problems, then how the last scan ended early
  const SeriesOpenReport& open_report() const { return report_; }
  bool has_many_steps_in_one_file() const;  // a multi-step dump or XYZ file (else one step per file)

  // The first step whose timestep is `timestep`, if any.
  std::optional<std::size_t> find_timestep(std::int64_t timestep) const;

  // Parses step k only. Throws InputError (file, line, field) for a step that does not load, and
  // for a step whose ids repeat (naming the id and the step).
  LoadedStep load_step(std::size_t k) const;

  // Follow: picks up steps appended to a growing file (scanning from the end of the last
  // complete step only) or new files at the end of a numbered series. A file that shrank, was
  // replaced or rewritten, or a series whose earlier files changed, is listed again from scratch
  // and reported in the result's error.
  RefreshResult refresh();

 private:
  SeriesIndex build() const;  // a scan of the whole source
  void scan_in_file_from_end(SeriesIndex& index) const;
  void add_file_steps(SeriesIndex& index, std::size_t first_file) const;
  // Writes the index to the first of its locations that works; returns why none did (else empty).
  std::string save(const SeriesIndex& index, std::string& written_to) const;
  bool worth_keeping(const SeriesIndex& index) const;

  std::string source_;
  SeriesOptions options_;
  SeriesOpenReport report_;
  mutable std::mutex mutex_;  // guards index_
  std::mutex refresh_mutex_;
  SeriesIndex index_;
};

// "the series has N steps (0..N-1)": what every refusal of a step index past the end says.
std::string steps_of(const SceneSeries& series);

// Throws InputError naming the step and the id when two particles of `scene` share an id.
std::vector<std::int64_t> step_ids(const Scene& scene, const std::string& where);

}  // namespace vicinity
