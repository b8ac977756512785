// TextureCache: the render-ready 8-bit TextureSet of a texture file, kept beside it so that the
// next load reads it instead of decoding the OpenEXR file. Decoding a 1M-particle file inflates
// 512 MB of half texels (0.5 s on 2 cores by the chunk reader; a codebook storage's k-means adds
// 1 s); the set itself is 51 MB at the default tolerance, a tenth of that, and reads back with
// one zstd stream into its final memory.
//
// A cache belongs to one texture file, one tolerance and one storage: its header holds the file's
// size, mtime (nanoseconds) and inode, the tolerance, the storage and kTextureSetVersion (raised
// whenever TextureSet::Builder's quantisation or levels change). Any difference, a truncated or corrupted cache
// (zstd's checksum) or another format makes read_texture_cache() answer "none", and the caller
// decodes the file as before: a cache can make a load faster, never wrong. Written atomically
// (base/AtomicFile), so concurrent loads never see half a cache.
//
// Layout (little-endian): the 16-byte magic "vicinity-texset\n", then the header below, then one
// zstd frame (with checksum) of the resolution table (1 byte a particle, 0 for a codeword), the
// texels (every particle's but the codewords', in particle order), the light plane
// (resolution^2 bytes a particle, or none), the codebook (resolution^2 bytes a codeword) and the
// codeword particles' indices (2 bytes each, in particle order); the last two are empty but with
// codebook storage.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>

#include "base/FileStamp.h"
#include "textures/TextureSet.h"

namespace vicinity {

// Raised whenever TextureSet::Builder would turn the same file into other texels.
// 2: the compact level, and the storage in the key; 3: the codebook, and its sizes in the header.
inline constexpr std::uint32_t kTextureSetVersion = 3;

struct TextureCacheKey {
  FileStamp source;  // of the texture file
  std::int32_t tolerance = 0;
  TextureStorage storage = TextureStorage::kFull;
  bool operator==(const TextureCacheKey&) const = default;
};

// The key of texture file `source` loaded at `tolerance` and `storage`; nullopt when it cannot be stat'ed.
std::optional<TextureCacheKey> texture_cache_key(const std::filesystem::path& source, int tolerance, TextureStorage storage);

// Where the cache of `source` at `tolerance` and `storage` lives: beside it, hidden,
// ".NAME.tT.vicinity-texset" (full), ".NAME.tT.c.vicinity-texset" (compact) or
// ".NAME.tT.cb.vicinity-texset" (codebook).
std::filesystem::path texture_cache_path(const std::filesystem::path& source, int tolerance, TextureStorage storage);

// The cached set when `cache` exists, has exactly `key` and reads back whole; else nullopt.
std::optional<TextureSet> read_texture_cache(const std::filesystem::path& cache, const TextureCacheKey& key);

// Writes `set` as the cache for `key`. Throws InputError when the directory is not writable.
void write_texture_cache(const std::filesystem::path& cache, const TextureCacheKey& key, const TextureSet& set);

// Removes every cache of `source` (any tolerance) and their temporaries, as whoever deletes a
// texture file must (the job queue does); returns how many files went.
std::size_t remove_texture_caches(const std::filesystem::path& source);

}  // namespace vicinity
