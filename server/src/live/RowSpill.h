// RowSpill: a live bake's float rows (AO and inside flags, the texture file's layout) on disk
// while the bake runs, so a converged bake writes the CLI's file and builds its TextureSet from
// the exact values, and a later crop can take rows it provably shares (live/Reuse.h), without
// holding 1.25 KB a particle in memory. An unlinked temporary file: gone with the process.
// Rows are written by any thread (pwrite at the row's offset), one thread per row at a time: a
// row may be written partially (the texels a view needed first) any number of times before it
// is written complete, once; has() says which rows are complete.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <vector>

namespace vicinity {

class RowSpill {
 public:
  // Throws InputError when no file can be created in `dir` (empty: the temp directory).
  RowSpill(std::size_t rows, std::size_t texels, const std::filesystem::path& dir);
  ~RowSpill();
  RowSpill(const RowSpill&) = delete;
  RowSpill& operator=(const RowSpill&) = delete;

  std::size_t rows() const { return rows_; }
  std::size_t texels() const { return texels_; }

  // Any thread. Throws InputError on an I/O error (a full disk).
  void write(std::size_t row, std::span<const float> ao, std::span<const std::uint8_t> inside, bool complete = true);
  bool has(std::size_t row) const { return written_[row].load(std::memory_order_acquire) != 0; }
  // One written row (complete or partial) into `ao` and `inside` (texels() each).
  void read(std::size_t row, std::span<float> ao, std::span<std::uint8_t> inside) const;
  // Every row in order, in chunks: rows(ao, inside) with whole rows, valid during the call.
  using Chunk = std::function<void(std::span<const float> ao, std::span<const std::uint8_t> inside)>;
  void read_all(const Chunk& rows) const;

 private:
  void read_at(void* out, std::size_t bytes, std::size_t offset) const;
  void read_bytes(std::size_t first_row, std::size_t count, std::uint8_t* out) const;
  std::size_t rows_, texels_, row_bytes_;
  int fd_ = -1;
  std::unique_ptr<std::atomic<std::uint8_t>[]> written_;
};

}  // namespace vicinity
