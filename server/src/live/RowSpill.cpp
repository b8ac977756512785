#include "live/RowSpill.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "base/Check.h"
#include "base/InputError.h"

namespace vicinity {

RowSpill::RowSpill(std::size_t rows, std::size_t texels, const std::filesystem::path& dir)
    : rows_(rows), texels_(texels), row_bytes_(texels * (sizeof(float) + 1)),
      written_(std::make_unique<std::atomic<std::uint8_t>[]>(rows)) {
  std::string path = ((dir.empty() ? std::filesystem::temp_directory_path() : dir) / "vicinity-live-XXXXXX").string();
  fd_ = ::mkstemp(path.data());
  if (fd_ < 0) throw InputError("live bake: cannot create a spill file " + path + ": " + std::strerror(errno));
  ::unlink(path.c_str());  // gone with the process, whatever happens
  for (std::size_t k = 0; k < rows; ++k) written_[k].store(0, std::memory_order_relaxed);
}

RowSpill::~RowSpill() {
  if (fd_ >= 0) ::close(fd_);
}

void RowSpill::write(std::size_t row, std::span<const float> ao, std::span<const std::uint8_t> inside, bool complete) {
  VICINITY_CHECK(row < rows_ && ao.size() == texels_ && inside.size() == texels_);
  // Two writes at the row's offset: the layout is ao then inside, as read_bytes() expects.
  const auto offset = static_cast<off_t>(row * row_bytes_);
  const auto put = [&](const void* data, std::size_t bytes, off_t at) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    for (std::size_t done = 0; done < bytes;) {
      const ssize_t w = ::pwrite(fd_, p + done, bytes - done, at + static_cast<off_t>(done));
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) throw InputError(std::string("live bake: writing the spill file failed: ") + std::strerror(errno));
      done += static_cast<std::size_t>(w);
    }
  };
  put(ao.data(), texels_ * sizeof(float), offset);
  put(inside.data(), texels_, offset + static_cast<off_t>(texels_ * sizeof(float)));
  if (complete) written_[row].store(1, std::memory_order_release);
}

void RowSpill::read_at(void* out, std::size_t bytes, std::size_t offset) const {
  auto* const p = static_cast<std::uint8_t*>(out);
  for (std::size_t done = 0; done < bytes;) {
    const ssize_t r = ::pread(fd_, p + done, bytes - done, static_cast<off_t>(offset + done));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) throw InputError(std::string("live bake: reading the spill file failed: ") + (r < 0 ? std::strerror(errno) : "short file"));
    done += static_cast<std::size_t>(r);
  }
}

void RowSpill::read_bytes(std::size_t first_row, std::size_t count, std::uint8_t* out) const {
  read_at(out, count * row_bytes_, first_row * row_bytes_);
}

void RowSpill::read(std::size_t row, std::span<float> ao, std::span<std::uint8_t> inside) const {
  VICINITY_CHECK(row < rows_ && ao.size() == texels_ && inside.size() == texels_);
  // Straight into the caller's rows: the live bake's full pass reads its partial rows here.
  read_at(ao.data(), texels_ * sizeof(float), row * row_bytes_);
  read_at(inside.data(), texels_, row * row_bytes_ + texels_ * sizeof(float));
}

void RowSpill::read_all(const Chunk& rows) const {
  constexpr std::size_t kChunk = 2048;
  std::vector<std::uint8_t> bytes(kChunk * row_bytes_);
  std::vector<float> ao(kChunk * texels_);
  std::vector<std::uint8_t> inside(kChunk * texels_);
  for (std::size_t first = 0; first < rows_; first += kChunk) {
    const std::size_t count = std::min(kChunk, rows_ - first);
    read_bytes(first, count, bytes.data());
    for (std::size_t k = 0; k < count; ++k) {
      std::memcpy(ao.data() + k * texels_, bytes.data() + k * row_bytes_, texels_ * sizeof(float));
      std::memcpy(inside.data() + k * texels_, bytes.data() + k * row_bytes_ + texels_ * sizeof(float), texels_);
    }
    rows(std::span<const float>(ao.data(), count * texels_), std::span<const std::uint8_t>(inside.data(), count * texels_));
  }
}

}  // namespace vicinity
