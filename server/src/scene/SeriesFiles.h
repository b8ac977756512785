// SeriesFiles: which files a series source names, in step order, and what each one is on disk.
//   a glob pattern ("run/frame_*.ply", any of * ? [ ]): the matching regular files;
//   a directory: its files with a particle-format extension (.ply .csv .lammpstrj .dump .xyz ...);
//   anything else: that one file.
// Files are sorted naturally: runs of digits compare as numbers, so frame_9 comes before frame_10
// whether or not the numbers are zero-padded. Hidden files (a leading '.', e.g. the series index)
// are never steps.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vicinity {

// What a file is on disk: an index keyed by these notices a change (an append grows size and
// mtime, a replacement changes the inode or shrinks the size).
struct FileStamp {
  std::uint64_t size = 0;
  std::int64_t mtime_ns = 0;
  std::uint64_t inode = 0;
  bool operator==(const FileStamp&) const = default;
};

// Throws InputError naming the path when it cannot be read.
FileStamp stamp_of(const std::string& path);

bool is_glob_pattern(const std::string& source);

// The files of `source` in step order. Throws InputError when there are none (a pattern that
// matches nothing, an empty directory, a file that does not exist).
std::vector<std::string> series_files(const std::string& source);

// a < b in natural order (digit runs as numbers, then the plain string order).
bool natural_less(const std::string& a, const std::string& b);

// The number in a file name that orders it in its series (the last run of digits in the name
// without its extension: "frame_0012.ply" -> 12, "dump.1000" -> 1000), if any.
std::optional<std::int64_t> number_in_name(const std::string& path);

}  // namespace vicinity
