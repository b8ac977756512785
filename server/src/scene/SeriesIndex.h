// SeriesIndex: where each step of a series is (file, byte offset, first line), what it declares
// (particle count, timestep), and the stamps (size, mtime, inode) of the files it was built from;
// a small text file, so a series of a thousand steps opens without reading its data again.
// An index whose stamps no longer match the files is stale: SceneSeries (scene/Series.h) builds
// it again, or, for a file that only grew, scans the appended part.
//
// Where it is kept (index_locations()): for the CLI beside the source, ".NAME.vicinity-index"
// (hidden, so a directory series never takes it for a step), else, when that directory is not
// writable, in $XDG_CACHE_HOME/vicinity (~/.cache/vicinity); for the server in its state
// directory. Written atomically (base/AtomicFile): a reader sees the old index or the new one.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scene/LoadOptions.h"
#include "scene/SeriesFiles.h"

namespace vicinity {

// One step: where it is and what its header says.
struct StepInfo {
  std::size_t file = 0;                 // into SeriesIndex::files
  std::uint64_t offset = 0;             // first byte of the step in that file
  std::uint64_t line = 1;               // its first line, 1-based (text formats)
  std::optional<std::uint64_t> count;   // declared particles; nullopt: the format does not say up front
  std::optional<std::int64_t> timestep; // LAMMPS ITEM: TIMESTEP, XYZ timestep=, else the number in the file name
  std::optional<double> time;           // extended XYZ Time=
};

struct IndexedFile {
  std::string path;
  FileStamp stamp;
};

struct SeriesIndex {
  static constexpr int kVersion = 1;
  // InFile: one file holds every step (LAMMPS dump, XYZ); Files: each file is one step.
  enum class Kind { InFile, Files };

  Kind kind = Kind::InFile;
  Format format = Format::Auto;
  std::string source;                 // as given: a file, a pattern or a directory
  std::vector<IndexedFile> files;     // every file of the source, listed steps or not
  std::string columns;                // the first step's columns; steps with others are left out
  std::vector<StepInfo> steps;
  std::uint64_t end_offset = 0;       // InFile: after the last complete step (where follow scans on)
  std::uint64_t end_line = 0;         // the line before end_offset
  std::vector<std::string> problems;  // steps left out, timesteps out of order (each "FILE:LINE: what")
  std::string tail_problem;           // InFile: how the last scan ended early (a truncated last step), if it did
};

std::string serialize_index(const SeriesIndex& index);
// nullopt for anything that is not an index of this version (an old or damaged file is rebuilt).
std::optional<SeriesIndex> parse_index(std::string_view text);

std::optional<SeriesIndex> read_index_file(const std::filesystem::path& path);
// Throws InputError when the file cannot be written.
void write_index_file(const SeriesIndex& index, const std::filesystem::path& path);

// Where the index of `source` is looked for, in order; it is written to the first that works.
// An empty state_dir: beside the source, then the user's cache directory; else state_dir alone.
std::vector<std::filesystem::path> index_locations(const std::string& source, const std::filesystem::path& state_dir);

}  // namespace vicinity
