// FileStamp: what a file is on disk, as a cache or an index keyed to it checks: its size, mtime
// (nanoseconds) and inode. An append grows size and mtime, a rewrite changes the mtime, a
// replacement (write a temporary, rename it over) the inode. Used by the series index
// (scene/SeriesIndex.h) and the cache of loaded textures (textures/TextureCache.h).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace vicinity {

struct FileStamp {
  std::uint64_t size = 0;
  std::int64_t mtime_ns = 0;
  std::uint64_t inode = 0;
  bool operator==(const FileStamp&) const = default;
};

// Throws InputError naming the path when it cannot be stat'ed.
FileStamp stamp_of(const std::string& path);
// The same, or nullopt.
std::optional<FileStamp> try_stamp_of(const std::string& path);

}  // namespace vicinity
