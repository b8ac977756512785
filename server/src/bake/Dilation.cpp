#include "bake/Dilation.h"

namespace vicinity {

void dilate_inside(int res, std::span<float> ao, std::span<const std::uint8_t> inside, DilationScratch& scratch) {
  const std::size_t n = static_cast<std::size_t>(res) * res;
  std::vector<std::uint8_t>& filled = scratch.filled;
  filled.assign(inside.begin(), inside.end());
  std::size_t missing = 0;
  for (std::uint8_t& f : filled) {
    f = !f;  // 1 = has a value
    missing += !f;
  }
  if (missing == 0) return;
  if (missing == n) {  // buried: nothing to spread from
    for (float& v : ao) v = 0.f;
    return;
  }
  std::vector<float>& next = scratch.next;
  next.assign(ao.begin(), ao.end());
  std::vector<std::uint8_t>& next_filled = scratch.next_filled;
  next_filled = filled;
  while (missing > 0) {
    for (int j = 0; j < res; ++j)
      for (int i = 0; i < res; ++i) {
        const std::size_t k = static_cast<std::size_t>(j) * res + i;
        if (filled[k]) continue;
        float sum = 0.f;
        int count = 0;
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int jj = j + dj;
            if ((di == 0 && dj == 0) || jj < 0 || jj >= res) continue;  // clamped in latitude
            const int ii = (i + di + res) % res;                         // wraps in longitude
            const std::size_t q = static_cast<std::size_t>(jj) * res + ii;
            if (filled[q]) sum += ao[q], ++count;
          }
        if (count > 0) {
          next[k] = sum / static_cast<float>(count);
          next_filled[k] = 1;
          --missing;
        }
      }
    std::copy(next.begin(), next.end(), ao.begin());
    filled = next_filled;
  }
}

}  // namespace vicinity
