#include "textures/TextureCache.h"

#include <zstd.h>

#include <bit>
#include <cstdio>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "base/AtomicFile.h"
#include "base/Check.h"
#include "base/InputError.h"

namespace vicinity {

namespace {

static_assert(std::endian::native == std::endian::little, "the cache header is written as it is in memory");

constexpr char kMagic[16] = {'v', 'i', 'c', 'i', 'n', 'i', 't', 'y', '-', 't', 'e', 'x', 's', 'e', 't', '\n'};
constexpr std::size_t kChunk = std::size_t{1} << 20;

struct Header {
  std::uint32_t version;
  std::int32_t tolerance;
  std::uint64_t source_bytes;
  std::int64_t source_mtime_ns;
  std::uint64_t source_inode;
  std::int32_t resolution;
  float light_max;
  std::uint64_t count;
  std::uint64_t texel_bytes;
  std::uint64_t light_bytes;
  std::uint32_t storage;  // TextureStorage
  std::uint32_t codewords;  // in the codebook
  std::uint64_t codeword_particles;  // particles stored as a codeword
};
static_assert(sizeof(Header) == 80);

struct FreeCCtx {
  void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
};
struct FreeDCtx {
  void operator()(ZSTD_DCtx* d) const { ZSTD_freeDCtx(d); }
};

// Streams bytes through one zstd frame into an AtomicFile.
class FrameWriter {
 public:
  FrameWriter(AtomicFile& file, std::uint64_t total) : file_(file), cctx_(ZSTD_createCCtx()), out_(kChunk) {
    if (!cctx_) throw InputError(file.path().string() + ": out of memory for zstd");
    ZSTD_CCtx_setParameter(cctx_.get(), ZSTD_c_compressionLevel, 1);
    ZSTD_CCtx_setParameter(cctx_.get(), ZSTD_c_checksumFlag, 1);
    ZSTD_CCtx_setParameter(cctx_.get(), ZSTD_c_nbWorkers, 2);  // refused (and ignored) by a single-threaded libzstd
    ZSTD_CCtx_setPledgedSrcSize(cctx_.get(), total);
  }
  void add(std::span<const std::uint8_t> bytes) { run(bytes, ZSTD_e_continue); }
  void finish() { run({}, ZSTD_e_end); }

 private:
  void run(std::span<const std::uint8_t> bytes, ZSTD_EndDirective mode) {
    ZSTD_inBuffer in{bytes.data(), bytes.size(), 0};
    for (;;) {
      ZSTD_outBuffer out{out_.data(), out_.size(), 0};
      const std::size_t left = ZSTD_compressStream2(cctx_.get(), &out, &in, mode);
      if (ZSTD_isError(left)) throw InputError(file_.path().string() + ": zstd: " + ZSTD_getErrorName(left));
      file_.write(out_.data(), out.pos);
      if (mode == ZSTD_e_end ? left == 0 : in.pos == in.size) return;
    }
  }
  AtomicFile& file_;
  std::unique_ptr<ZSTD_CCtx, FreeCCtx> cctx_;
  std::vector<std::uint8_t> out_;
};

// Reads one zstd frame from `file` into the given buffers in turn; false on any error, or when
// the frame holds more or fewer bytes than they do, or anything follows it.
bool read_frame(std::FILE* file, std::span<const std::span<std::uint8_t>> targets) {
  std::unique_ptr<ZSTD_DCtx, FreeDCtx> dctx(ZSTD_createDCtx());
  if (!dctx) return false;
  std::vector<std::uint8_t> chunk(kChunk);
  ZSTD_inBuffer in{chunk.data(), 0, 0};
  std::size_t frame_left = 1;  // what ZSTD_decompressStream last said: 0 once the frame is complete
  const auto refill = [&] {
    in.size = std::fread(chunk.data(), 1, chunk.size(), file);
    in.pos = 0;
    return in.size > 0;
  };
  for (const std::span<std::uint8_t> target : targets) {
    ZSTD_outBuffer out{target.data(), target.size(), 0};
    while (out.pos < out.size) {
      if (in.pos == in.size && !refill()) return false;  // truncated
      frame_left = ZSTD_decompressStream(dctx.get(), &out, &in);
      if (ZSTD_isError(frame_left)) return false;  // corrupted (the checksum included)
      if (frame_left == 0 && out.pos < out.size) return false;  // the frame ended early
    }
  }
  // The frame must end here: its checksum is read and checked with its last block.
  while (frame_left != 0) {
    if (in.pos == in.size && !refill()) return false;
    std::uint8_t extra;
    ZSTD_outBuffer out{&extra, 1, 0};
    frame_left = ZSTD_decompressStream(dctx.get(), &out, &in);
    if (ZSTD_isError(frame_left) || out.pos != 0) return false;  // an error, or more bytes than expected
  }
  return in.pos == in.size && std::fgetc(file) == EOF;
}

}  // namespace

std::optional<TextureCacheKey> texture_cache_key(const std::filesystem::path& source, int tolerance, TextureStorage storage) {
  const std::optional<FileStamp> stamp = try_stamp_of(source.string());
  if (!stamp) return std::nullopt;
  return TextureCacheKey{*stamp, tolerance, storage};
}

std::filesystem::path texture_cache_path(const std::filesystem::path& source, int tolerance, TextureStorage storage) {
  return source.parent_path() / ("." + source.filename().string() + ".t" + std::to_string(tolerance) +
                                 (storage == TextureStorage::kCompact ? ".c" : storage == TextureStorage::kCodebook ? ".cb" : "") +
                                 ".vicinity-texset");
}

std::optional<TextureSet> read_texture_cache(const std::filesystem::path& cache, const TextureCacheKey& key) {
  const FilePtr file(std::fopen(cache.c_str(), "rb"));
  if (!file) return std::nullopt;
  char magic[sizeof kMagic];
  Header h{};
  if (std::fread(magic, 1, sizeof magic, file.get()) != sizeof magic || std::memcmp(magic, kMagic, sizeof magic) != 0 ||
      std::fread(&h, sizeof h, 1, file.get()) != 1)
    return std::nullopt;
  if (h.version != kTextureSetVersion || h.storage > static_cast<std::uint32_t>(TextureStorage::kCodebook)) return std::nullopt;
  const TextureCacheKey stored{{h.source_bytes, h.source_mtime_ns, h.source_inode}, h.tolerance, static_cast<TextureStorage>(h.storage)};
  if (!(stored == key) || h.resolution < 1 || h.resolution > 255) return std::nullopt;
  // Sizes a header can claim are bounded by what its own resolution allows, and the buffers are
  // made only then: a damaged header cannot ask for more than its texture file's worth.
  const std::uint64_t full = static_cast<std::uint64_t>(h.resolution) * static_cast<std::uint64_t>(h.resolution);
  if (h.count > (std::uint64_t{1} << 32) || h.codeword_particles > h.count || h.texel_bytes > (h.count - h.codeword_particles) * full ||
      h.texel_bytes < h.count - h.codeword_particles || (h.light_bytes != 0 && h.light_bytes != h.count * full) ||
      h.codewords > 65536 || h.codewords > h.codeword_particles || (h.codewords == 0) != (h.codeword_particles == 0) ||
      h.source_bytes == 0)
    return std::nullopt;
  std::vector<std::uint8_t> resolution_of(h.count), light(h.light_bytes), codebook(h.codewords * full);
  std::vector<std::uint16_t> words(h.codeword_particles);
  auto texels = std::make_unique_for_overwrite<std::uint8_t[]>(std::max<std::uint64_t>(h.texel_bytes, 1));
  const std::span<std::uint8_t> targets[] = {resolution_of, {texels.get(), h.texel_bytes}, light, codebook,
                                             {reinterpret_cast<std::uint8_t*>(words.data()), words.size() * sizeof(std::uint16_t)}};
  if (!read_frame(file.get(), targets)) return std::nullopt;
  try {
    return TextureSet::from_flat(cache.string(), h.resolution, std::move(resolution_of), std::move(texels), h.texel_bytes,
                                 h.light_max, std::move(light), std::move(codebook), words);
  } catch (const InputError&) {
    return std::nullopt;  // a table that does not fit its texels: decode the file instead
  }
}

void write_texture_cache(const std::filesystem::path& cache, const TextureCacheKey& key, const TextureSet& set) {
  const std::size_t count = set.size();
  std::uint64_t texel_bytes = 0;
  std::vector<std::uint16_t> words;  // of the codeword particles, in order
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint8_t r = set.resolution_table()[k];
    texel_bytes += std::uint64_t{r} * r;
    if (r == 0) words.push_back(set.codeword_of(k));
  }
  Header h{};
  h.version = kTextureSetVersion;
  h.tolerance = key.tolerance;
  h.source_bytes = key.source.size;
  h.source_mtime_ns = key.source.mtime_ns;
  h.source_inode = key.source.inode;
  h.resolution = set.resolution();
  h.light_max = set.light_max();
  h.count = count;
  h.texel_bytes = texel_bytes;
  h.light_bytes = set.light_texels().size();
  h.storage = static_cast<std::uint32_t>(key.storage);
  const std::size_t full = static_cast<std::size_t>(set.resolution()) * static_cast<std::size_t>(set.resolution());
  h.codewords = static_cast<std::uint32_t>(set.codebook().size() / full);
  h.codeword_particles = words.size();

  AtomicFile file(cache);
  file.write(kMagic, sizeof kMagic);
  file.write(&h, sizeof h);
  FrameWriter frame(file, count + texel_bytes + h.light_bytes + set.codebook().size() + words.size() * sizeof(std::uint16_t));
  frame.add(set.resolution_table());
  // Consecutive particles' texels are contiguous within a slab: one call per run.
  const std::uint8_t* run = nullptr;
  std::size_t run_bytes = 0;
  for (std::size_t k = 0; k < count; ++k) {
    if (set.is_codeword(k)) continue;  // its texels are the codebook's
    const std::uint8_t* t = set.texels(k);
    const std::size_t bytes = static_cast<std::size_t>(set.resolution_of(k)) * static_cast<std::size_t>(set.resolution_of(k));
    if (run && t == run + run_bytes) {
      run_bytes += bytes;
      continue;
    }
    if (run) frame.add({run, run_bytes});
    run = t;
    run_bytes = bytes;
  }
  if (run) frame.add({run, run_bytes});
  frame.add(set.light_texels());
  frame.add(set.codebook());
  frame.add({reinterpret_cast<const std::uint8_t*>(words.data()), words.size() * sizeof(std::uint16_t)});
  frame.finish();
  file.commit();
}

std::size_t remove_texture_caches(const std::filesystem::path& source) {
  const std::string prefix = "." + source.filename().string() + ".t";
  std::size_t removed = 0;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(source.parent_path(), ec)) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with(prefix) && name.find(".vicinity-texset") != std::string::npos && std::filesystem::remove(entry.path(), ec))
      ++removed;
  }
  return removed;
}

}  // namespace vicinity
