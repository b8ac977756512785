#include "textures/ZipChunkReader.h"

#include <libdeflate.h>
#include <openexr.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>

#include "base/Check.h"
#include "base/InputError.h"
#include "textures/ZipBytes.h"

namespace vicinity::texture_file {

// A file's bytes are little-endian: the rows are copied out as they are.
static_assert(std::endian::native == std::endian::little, "texture files are read on little-endian hosts only");

namespace {

struct FinishContext {
  void operator()(exr_context_t context) const { exr_finish(&context); }
};
using CoreContext = std::unique_ptr<std::remove_pointer_t<exr_context_t>, FinishContext>;

struct FreeInflater {
  void operator()(libdeflate_decompressor* inflater) const { libdeflate_free_decompressor(inflater); }
};
using Inflater = std::unique_ptr<libdeflate_decompressor, FreeInflater>;

// pread until `size` bytes or the end of the file: the Core's reads of header, offset table and
// chunks, from any thread.
int64_t read_at(exr_const_context_t context, void* fd, void* buffer, uint64_t size, uint64_t offset, exr_stream_error_func_ptr_t error) {
  auto* out = static_cast<char*>(buffer);
  uint64_t done = 0;
  while (done < size) {
    const ssize_t got = ::pread(*static_cast<const int*>(fd), out + done, size - done, static_cast<off_t>(offset + done));
    if (got == 0) break;
    if (got < 0) {
      if (errno == EINTR) continue;
      return error(context, EXR_ERR_READ_IO, "%s", std::strerror(errno));
    }
    done += static_cast<uint64_t>(got);
  }
  return static_cast<int64_t>(done);
}

int64_t file_size(exr_const_context_t, void* fd) {
  struct stat st {};
  return ::fstat(*static_cast<const int*>(fd), &st) == 0 ? static_cast<int64_t>(st.st_size) : -1;
}

// Errors come back as result codes and are reported with the file's name by the caller; the
// Core's default handler would print them to stderr as well.
void quiet(exr_const_context_t, exr_result_t, const char*) {}

// One thread's inflater and buffers, grown to the largest chunk and then reused.
struct ChunkScratch {
  Inflater inflater{libdeflate_alloc_decompressor()};
  std::vector<std::uint8_t> packed, inflated, bytes;
};

}  // namespace

struct ZipChunkReader::Context {
  int fd;  // the Core's user data: its reads go to the caller's file
  CoreContext core;
  mutable tbb::enumerable_thread_specific<ChunkScratch> scratch;
};

std::unique_ptr<ZipChunkReader> ZipChunkReader::open(const std::string& path, int fd, std::size_t width, const std::vector<std::string>& channels) {
  auto context = std::make_unique<Context>();
  context->fd = fd;
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.error_handler_fn = &quiet;
  init.user_data = &context->fd;
  init.read_fn = &read_at;
  init.size_fn = &file_size;
  init.flags = EXR_CONTEXT_FLAG_SILENT_HEADER_PARSE;
  exr_context_t raw = nullptr;
  const exr_result_t started = exr_start_read(&raw, path.c_str(), &init);
  context->core.reset(raw);
  if (started != EXR_ERR_SUCCESS) return nullptr;
  int parts = 0;
  exr_storage_t storage{};
  exr_compression_t compression{};
  exr_attr_box2i_t window{};
  const exr_attr_chlist_t* list = nullptr;
  int32_t lines = 0;
  if (exr_get_count(raw, &parts) != EXR_ERR_SUCCESS || parts != 1 || exr_get_storage(raw, 0, &storage) != EXR_ERR_SUCCESS ||
      storage != EXR_STORAGE_SCANLINE || exr_get_compression(raw, 0, &compression) != EXR_ERR_SUCCESS ||
      (compression != EXR_COMPRESSION_ZIP && compression != EXR_COMPRESSION_ZIPS) ||
      exr_get_data_window(raw, 0, &window) != EXR_ERR_SUCCESS ||
      std::int64_t(window.max.x) - window.min.x + 1 != static_cast<std::int64_t>(width) ||
      exr_get_scanlines_per_chunk(raw, 0, &lines) != EXR_ERR_SUCCESS || lines < 1 ||
      exr_get_channels(raw, 0, &list) != EXR_ERR_SUCCESS || !list || list->num_channels != static_cast<int>(channels.size()))
    return nullptr;
  for (std::size_t c = 0; c < channels.size(); ++c) {
    const exr_attr_chlist_entry_t& entry = list->entries[c];
    if (entry.pixel_type != EXR_PIXEL_HALF || entry.x_sampling != 1 || entry.y_sampling != 1 ||
        std::string_view(entry.name.str, static_cast<std::size_t>(entry.name.length)) != channels[c])
      return nullptr;
  }
  return std::unique_ptr<ZipChunkReader>(new ZipChunkReader(path, width, channels.size(), lines, window.min.y, std::move(context)));
}

ZipChunkReader::ZipChunkReader(std::string path, std::size_t width, std::size_t channels, int lines, int y0, std::unique_ptr<Context> context)
    : path_(std::move(path)), width_(width), channels_(channels), lines_(lines), y0_(y0), context_(std::move(context)) {}

ZipChunkReader::~ZipChunkReader() = default;

void ZipChunkReader::read(std::uint64_t first, std::size_t count, std::span<std::uint16_t* const> planes) const {
  VICINITY_CHECK_EQ(planes.size(), channels_);
  if (count == 0) return;
  const auto lines = static_cast<std::uint64_t>(lines_);
  const std::uint64_t first_chunk = first / lines, end_chunk = (first + count - 1) / lines + 1;
  tbb::parallel_for(tbb::blocked_range<std::uint64_t>(first_chunk, end_chunk), [&](const tbb::blocked_range<std::uint64_t>& range) {
    for (std::uint64_t chunk = range.begin(); chunk != range.end(); ++chunk) read_chunk(chunk, first, count, planes);
  });
}

void ZipChunkReader::read_chunk(std::uint64_t chunk, std::uint64_t first, std::size_t count, std::span<std::uint16_t* const> planes) const {
  const auto lines = static_cast<std::uint64_t>(lines_);
  const std::uint64_t chunk_row = chunk * lines;
  const auto fail = [&](const std::string& what) {
    throw InputError(path_ + ": rows " + std::to_string(chunk_row) + "-" + std::to_string(chunk_row + lines - 1) + ": " + what);
  };
  exr_const_context_t core = context_->core.get();
  exr_chunk_info_t info{};
  if (const exr_result_t rv = exr_read_scanline_chunk_info(core, 0, y0_ + static_cast<int>(chunk_row), &info); rv != EXR_ERR_SUCCESS)
    fail(std::string("cannot find the chunk: ") + exr_get_error_code_as_string(rv));
  const std::size_t line_bytes = channels_ * width_ * sizeof(std::uint16_t);
  const auto height = static_cast<std::size_t>(info.height);
  if (info.height < 1 || static_cast<std::uint64_t>(info.height) > lines || info.unpacked_size != height * line_bytes)
    fail("the chunk's size does not match the header");
  // A chunk that deflate did not shrink is stored as it is (OpenEXR's rule for every compressor).
  if (info.packed_size == 0 || info.packed_size > info.unpacked_size) fail("the chunk's packed size is out of range");
  ChunkScratch& s = context_->scratch.local();
  if (!s.inflater) fail("out of memory for libdeflate");
  const auto packed_size = static_cast<std::size_t>(info.packed_size), unpacked_size = static_cast<std::size_t>(info.unpacked_size);
  if (s.packed.size() < packed_size) s.packed.resize(packed_size);
  if (s.bytes.size() < unpacked_size) s.bytes.resize(unpacked_size);
  if (const exr_result_t rv = exr_read_chunk(core, 0, &info, s.packed.data()); rv != EXR_ERR_SUCCESS)
    fail(std::string("cannot read the chunk: ") + exr_get_error_code_as_string(rv));
  if (packed_size == unpacked_size) {
    std::memcpy(s.bytes.data(), s.packed.data(), unpacked_size);
  } else {
    if (s.inflated.size() < unpacked_size) s.inflated.resize(unpacked_size);
    std::size_t inflated = 0;
    if (libdeflate_zlib_decompress(s.inflater.get(), s.packed.data(), packed_size, s.inflated.data(), unpacked_size, &inflated) !=
            LIBDEFLATE_SUCCESS ||
        inflated != unpacked_size)
      fail("corrupt zip data");
    zip_bytes::undo_predictor(s.inflated.data(), unpacked_size);
    zip_bytes::interleave(s.inflated.data(), unpacked_size, s.bytes.data());
  }
  // Each line holds every channel's samples in turn; the planes keep channels apart.
  const std::size_t plane_line = width_ * sizeof(std::uint16_t);
  for (std::size_t line = 0; line < height; ++line) {
    const std::uint64_t row = chunk_row + line;
    if (row < first || row >= first + count) continue;
    for (std::size_t c = 0; c < channels_; ++c)
      std::memcpy(planes[c] + (row - first) * width_, s.bytes.data() + line * line_bytes + c * plane_line, plane_line);
  }
}

}  // namespace vicinity::texture_file
