#include "textures/TextureCodebook.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "textures/Bilinear.h"

namespace vicinity::texture_codebook {

namespace {

// Sum of squared differences of two 8-bit textures. The fixed length of the common case lets the
// compiler vectorise it fully at -O2; it is the whole cost of training and assigning.
template <int N>
std::uint32_t squared_distance_fixed(const std::uint8_t* a, const std::uint8_t* b) {
  std::uint32_t d = 0;
  for (int q = 0; q < N; ++q) {
    const int e = int{a[q]} - int{b[q]};
    d += static_cast<std::uint32_t>(e * e);
  }
  return d;
}

std::uint32_t squared_distance(const std::uint8_t* a, const std::uint8_t* b, int texels) {
  if (texels == 256) return squared_distance_fixed<256>(a, b);
  std::uint32_t d = 0;
  for (int q = 0; q < texels; ++q) {
    const int e = int{a[q]} - int{b[q]};
    d += static_cast<std::uint32_t>(e * e);
  }
  return d;
}

// The nearest codeword (the lower index on ties).
std::uint32_t nearest(const std::uint8_t* texture, const std::vector<std::uint8_t>& words, std::size_t count, int texels) {
  std::uint32_t best = std::numeric_limits<std::uint32_t>::max(), best_word = 0;
  for (std::size_t w = 0; w < count; ++w) {
    const std::uint32_t d = squared_distance(texture, words.data() + w * static_cast<std::size_t>(texels), texels);
    if (d < best) {
      best = d;
      best_word = static_cast<std::uint32_t>(w);
    }
  }
  return best_word;
}

template <class F>
void parallel_over(std::size_t count, F&& f) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 64), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t k = range.begin(); k != range.end(); ++k) f(k);
  });
}

}  // namespace

std::array<float, 256> texel_noise(int samples, float gamma, float ao_max) {
  const double s = std::max(1, samples), g = gamma > 0.f ? gamma : 1.0, m = ao_max > 0.f ? ao_max : 1.0;
  std::array<float, 256> sigma{};
  for (int v = 0; v < 256; ++v) {
    // The linear value v stands for, its binomial deviation, and that carried through v = 255 (p / m)^(1 / g).
    const double p = std::max(m * std::pow(v / 255.0, g), 1.0 / s);
    const double sigma_p = std::sqrt(std::max(p * (1.0 - p), 1.0 / s) / s);
    const double steps = 255.0 / g * std::pow(m, -1.0 / g) * std::pow(p, 1.0 / g - 1.0) * sigma_p;
    sigma[static_cast<std::size_t>(v)] = static_cast<float>(std::max(steps, 2.0));
  }
  return sigma;
}

Codebook build_codebook(std::span<const std::uint8_t* const> textures, int texels, const std::array<float, 256>& noise, float fit_limit) {
  Codebook book;
  book.word_of.assign(textures.size(), -1);
  // A codeword (texels bytes) pays for itself only when several particles share it.
  const std::size_t count = std::min<std::size_t>(kMaxWords, textures.size() / 16);
  if (count == 0) return book;
  const auto stride = static_cast<std::size_t>(texels);

  // Lloyd's iterations on an evenly spaced sample, started from its farthest-first traversal
  // (each start the sampled texture farthest from the starts before it, so two starts never
  // split one shared texture between them); words stay 8-bit (the rounded means of their
  // members), as the set stores them.
  const std::size_t sample = std::min(textures.size(), kTrainingSample);
  const auto sampled = [&](std::size_t s) { return textures[s * textures.size() / sample]; };
  std::vector<std::uint8_t> words(count * stride);
  {
    std::vector<std::uint32_t> nearest_start(sample, std::numeric_limits<std::uint32_t>::max());
    std::size_t next = 0;
    for (std::size_t w = 0; w < count; ++w) {
      std::copy_n(sampled(next), stride, words.data() + w * stride);
      const std::uint8_t* start = words.data() + w * stride;
      parallel_over(sample, [&](std::size_t s) { nearest_start[s] = std::min(nearest_start[s], squared_distance(sampled(s), start, texels)); });
      next = static_cast<std::size_t>(std::max_element(nearest_start.begin(), nearest_start.end()) - nearest_start.begin());
    }
  }
  std::vector<std::uint32_t> word_of_sample(sample);
  std::vector<std::uint32_t> sums(count * stride);
  std::vector<std::uint32_t> members(count);
  for (int iteration = 0; iteration < kIterations; ++iteration) {
    parallel_over(sample, [&](std::size_t s) { word_of_sample[s] = nearest(sampled(s), words, count, texels); });
    std::fill(sums.begin(), sums.end(), 0u);
    std::fill(members.begin(), members.end(), 0u);
    for (std::size_t s = 0; s < sample; ++s) {
      const std::uint8_t* t = sampled(s);
      std::uint32_t* sum = sums.data() + word_of_sample[s] * stride;
      for (std::size_t q = 0; q < stride; ++q) sum[q] += t[q];
      ++members[word_of_sample[s]];
    }
    for (std::size_t w = 0; w < count; ++w)
      if (members[w] > 0)  // an empty cluster keeps its word
        for (std::size_t q = 0; q < stride; ++q)
          words[w * stride + q] = static_cast<std::uint8_t>((sums[w * stride + q] + members[w] / 2) / members[w]);
  }

  // Every texture to its nearest word, kept where it fits within the noise.
  std::vector<std::int32_t> chosen(textures.size(), -1);
  parallel_over(textures.size(), [&](std::size_t k) {
    const std::uint8_t* t = textures[k];
    const std::uint32_t w = nearest(t, words, count, texels);
    const std::uint8_t* word = words.data() + w * stride;
    float z2 = 0.f;
    for (std::size_t q = 0; q < stride; ++q) {
      const float z = (static_cast<float>(t[q]) - static_cast<float>(word[q])) / noise[t[q]];
      z2 += z * z;
    }
    if (z2 <= fit_limit * static_cast<float>(texels)) chosen[k] = static_cast<std::int32_t>(w);
  });
  // Only the words that pay for themselves: a word's texels cost what kMinMembers - 1 compact
  // textures (a quarter of its size each) do, so a word fewer textures fit is dropped, and they are
  // stored compactly. The rest are renumbered in order.
  std::vector<std::size_t> fitted(count, 0);
  for (const std::int32_t w : chosen)
    if (w >= 0) ++fitted[static_cast<std::size_t>(w)];
  std::vector<std::int32_t> renumbered(count, -1);
  std::int32_t next = 0;
  for (std::size_t w = 0; w < count; ++w)
    if (fitted[w] >= kMinMembers) {
      renumbered[w] = next++;
      book.words.insert(book.words.end(), words.begin() + static_cast<std::ptrdiff_t>(w * stride),
                        words.begin() + static_cast<std::ptrdiff_t>((w + 1) * stride));
    }
  for (std::size_t k = 0; k < chosen.size(); ++k)
    if (chosen[k] >= 0) book.word_of[k] = renumbered[static_cast<std::size_t>(chosen[k])];  // -1 for a dropped word
  return book;
}

bool reduced_fits(const std::uint8_t* compact, int compact_res, const std::uint8_t* reduced, int reduced_res,
                  const std::array<float, 256>& noise, float fit_limit) {
  float z2 = 0.f;
  for (int j = 0; j < compact_res; ++j)
    for (int i = 0; i < compact_res; ++i) {
      const float u = (static_cast<float>(i) + 0.5f) / static_cast<float>(compact_res);
      const float v = (static_cast<float>(j) + 0.5f) / static_cast<float>(compact_res);
      const float value = bilinear::lookup_with([reduced](int q) { return reduced[q]; }, reduced_res, u, v);
      const std::uint8_t c = compact[j * compact_res + i];
      const float z = (static_cast<float>(c) - value) / (0.5f * noise[c]);
      z2 += z * z;
    }
  return z2 <= fit_limit * static_cast<float>(compact_res * compact_res);
}

}  // namespace vicinity::texture_codebook
