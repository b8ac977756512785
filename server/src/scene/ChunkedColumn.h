// ChunkedColumn<T>: an append-only column for streaming loads.
// With an unknown count it grows in fixed-size blocks: unlike std::vector it never reallocates,
// so growing never holds two copies, and take() copies into one contiguous vector freeing each
// block once copied, so the peak while finishing is the data plus one column, not twice the data.
// When the count is known up front (reserve()), values go straight into the final vector.
#pragma once

#include <sys/mman.h>

#include <algorithm>
#include <cstddef>
#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace vicinity {

// Blocks are mapped pages, not malloc memory: glibc raises its mmap threshold after the first
// large free(), after which freed blocks would stay in the heap and keep counting as resident;
// munmap returns them to the system as take() copies them out.
struct PageDeleter {
  std::size_t bytes;
  void operator()(void* p) const { ::munmap(p, bytes); }
};

template <typename T>
class ChunkedColumn {
 public:
  static constexpr std::size_t kBlockShift = 16;  // 64 Ki elements per block
  static constexpr std::size_t kBlockSize = std::size_t{1} << kBlockShift;
  static constexpr std::size_t kBlockBytes = kBlockSize * sizeof(T);

  // Call before the first push_back; afterwards the column is one vector (no copy in take()).
  // Reserving costs address space only: pages become resident as they are written.
  void reserve(std::size_t n) { direct_.reserve(n); direct_mode_ = true; }

  void push_back(T value) {
    if (direct_mode_) {
      direct_.push_back(value);
      return;
    }
    const std::size_t offset = size_ & (kBlockSize - 1);
    if (offset == 0) add_block();
    current_[offset] = value;
    ++size_;
  }
  std::size_t size() const { return direct_mode_ ? direct_.size() : size_; }
  T operator[](std::size_t i) const {
    return direct_mode_ ? direct_[i] : block(i >> kBlockShift)[i & (kBlockSize - 1)];
  }

  // Moves the content into a contiguous vector and leaves this column empty.
  std::vector<T> take() {
    if (direct_mode_) return std::exchange(direct_, {});
    std::vector<T> out(size_);
    for (std::size_t b = 0, copied = 0; b < blocks_.size(); ++b) {
      const std::size_t n = std::min(kBlockSize, size_ - copied);
      std::copy(block(b), block(b) + n, out.data() + copied);
      copied += n;
      blocks_[b].reset();
    }
    blocks_.clear();
    current_ = nullptr;
    size_ = 0;
    return out;
  }

 private:
  using Block = std::unique_ptr<void, PageDeleter>;

  void add_block() {
    void* p = ::mmap(nullptr, kBlockBytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    blocks_.emplace_back(p, PageDeleter{kBlockBytes});
    current_ = static_cast<T*>(p);
  }
  const T* block(std::size_t b) const { return static_cast<const T*>(blocks_[b].get()); }

  std::vector<T> direct_;
  bool direct_mode_ = false;
  std::vector<Block> blocks_;
  T* current_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace vicinity
