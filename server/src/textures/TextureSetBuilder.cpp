// TextureSet::Builder (TextureSet.h): rows of half bits or floats to 8-bit texels by table, the
// level choice per particle (one value, the reduced level, compact), the slabs, and the codebook
// storage's second pass (TextureCodebook.h).
#include "textures/TextureSet.h"

#include <half.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "base/Check.h"
#include "textures/Bilinear.h"
#include "textures/TextureCodebook.h"

namespace vicinity {

namespace {

using bilinear::blend;
using bilinear::Tap;
using bilinear::tap_clamped;
using bilinear::tap_wrapped;

// Inverts the n x n matrix `a` (row-major) in place; `a` is well conditioned here (a Gram matrix
// of bilinear hat functions), so Gauss-Jordan with partial pivoting is enough.
void invert(std::vector<double>& a, int n) {
  std::vector<double> inv(static_cast<std::size_t>(n * n), 0.0);
  for (int i = 0; i < n; ++i) inv[static_cast<std::size_t>(i * n + i)] = 1.0;
  auto at = [n](std::vector<double>& m, int r, int c) -> double& { return m[static_cast<std::size_t>(r * n + c)]; };
  for (int c = 0; c < n; ++c) {
    int p = c;
    for (int r = c + 1; r < n; ++r)
      if (std::abs(at(a, r, c)) > std::abs(at(a, p, c))) p = r;
    VICINITY_CHECK(std::abs(at(a, p, c)) > 1e-12);
    for (int k = 0; k < n; ++k) std::swap(at(a, c, k), at(a, p, k)), std::swap(at(inv, c, k), at(inv, p, k));
    const double s = 1.0 / at(a, c, c);
    for (int k = 0; k < n; ++k) at(a, c, k) *= s, at(inv, c, k) *= s;
    for (int r = 0; r < n; ++r) {
      if (r == c) continue;
      const double f = at(a, r, c);
      if (f == 0.0) continue;
      for (int k = 0; k < n; ++k) at(a, r, k) -= f * at(a, c, k), at(inv, r, k) -= f * at(inv, c, k);
    }
  }
  a = std::move(inv);
}

constexpr std::size_t kSlabBytes = std::size_t{4} << 20;

// The m x m level of a full x full texture as the rounded mean of the texels each of its texels
// covers (full / m on a side). `out` may be `texels` itself: texel (a, b) reads full-resolution
// rows from b * full / m on, never one an earlier texel overwrote.
void box_filter(const std::uint8_t* texels, int full, int m, std::uint8_t* out) {
  const int s = full / m;
  for (int b = 0; b < m; ++b)
    for (int a = 0; a < m; ++a) {
      int sum = 0;
      for (int j = b * s; j < (b + 1) * s; ++j)
        for (int i = a * s; i < (a + 1) * s; ++i) sum += texels[j * full + i];
      out[b * m + a] = static_cast<std::uint8_t>((sum + s * s / 2) / (s * s));
    }
}

float half_value(std::uint16_t bits) {
  half h;
  h.setBits(bits);
  return static_cast<float>(h);
}

}  // namespace

// The reduced level of an R x R texture: its m x m candidates and their error at the R x R texel
// centres. Everything that depends only on (R, m) is precomputed: the taps of every full-resolution
// centre into the m x m level, and the least-squares operators. The bilinear lookup of an m x m
// level at the R x R centres is the separable linear map F = Av C Au^T (Au: R x m, wrapped; Av:
// R x m, clamped), so the least-squares C for texels F is Pv F Pu^T with P = (A^T A)^-1 A^T.
struct TextureSet::Builder::Reducer {
  int full, m;
  std::vector<Tap> tu, tv;       // per full-resolution column / row
  std::vector<int> affine_u;     // columns i whose neighbours i - 1 and i + 1 read the same two taps
  std::vector<float> pu, pv;     // m x full, row-major
  std::vector<float> g;          // full x m scratch
  std::vector<std::uint8_t> box, fit, chosen;  // chosen: what reduce() picked, for the caller

  Reducer(int full_res, int reduced) : full(full_res), m(reduced) {
    for (int i = 0; i < full; ++i) {
      const float c = (static_cast<float>(i) + 0.5f) / static_cast<float>(full);
      tu.push_back(tap_wrapped(c, m));
      tv.push_back(tap_clamped(c, m));
    }
    const auto same_taps = [&](int a, int b) {
      const Tap& ta = tu[static_cast<std::size_t>(a)];
      const Tap& tb = tu[static_cast<std::size_t>(b)];
      return ta.i0 == tb.i0 && ta.i1 == tb.i1;
    };
    for (int i = 1; i + 1 < full; ++i)
      if (same_taps(i - 1, i) && same_taps(i, i + 1)) affine_u.push_back(i);
    pu = pseudo_inverse(tu);
    pv = pseudo_inverse(tv);
    g.resize(static_cast<std::size_t>(full * m));
    box.resize(static_cast<std::size_t>(m * m));
    fit.resize(box.size());
    chosen.resize(box.size());
  }

  std::vector<float> pseudo_inverse(const std::vector<Tap>& taps) const {
    std::vector<double> a(static_cast<std::size_t>(full * m), 0.0);  // full x m
    for (int i = 0; i < full; ++i) {
      a[static_cast<std::size_t>(i * m + taps[static_cast<std::size_t>(i)].i0)] += 1.0 - taps[static_cast<std::size_t>(i)].w;
      a[static_cast<std::size_t>(i * m + taps[static_cast<std::size_t>(i)].i1)] += taps[static_cast<std::size_t>(i)].w;
    }
    std::vector<double> ata(static_cast<std::size_t>(m * m), 0.0);
    for (int r = 0; r < m; ++r)
      for (int c = 0; c < m; ++c)
        for (int i = 0; i < full; ++i) ata[static_cast<std::size_t>(r * m + c)] += a[static_cast<std::size_t>(i * m + r)] * a[static_cast<std::size_t>(i * m + c)];
    invert(ata, m);
    std::vector<float> p(static_cast<std::size_t>(m * full));
    for (int r = 0; r < m; ++r)
      for (int i = 0; i < full; ++i) {
        double s = 0;
        for (int c = 0; c < m; ++c) s += ata[static_cast<std::size_t>(r * m + c)] * a[static_cast<std::size_t>(i * m + c)];
        p[static_cast<std::size_t>(r * full + i)] = static_cast<float>(s);
      }
    return p;
  }

  // Max abs difference, in 8-bit steps, between lookups of the m x m `level` and the texels; once
  // it exceeds `limit`, some value above `limit` (a noisy texture fails within its first texels,
  // and only whether a level is within the tolerance matters then).
  float max_error(const std::uint8_t* level, const std::uint8_t* texels, float limit) const {
    float worst = 0;
    for (int j = 0; j < full; ++j) {
      const Tap y = tv[static_cast<std::size_t>(j)];
      const std::uint8_t* r0 = level + y.i0 * m;
      const std::uint8_t* r1 = level + y.i1 * m;
      for (int i = 0; i < full; ++i) {
        const Tap x = tu[static_cast<std::size_t>(i)];
        const float value = blend(r0[x.i0], r0[x.i1], r1[x.i0], r1[x.i1], x.w, y.w);
        worst = std::max(worst, std::abs(value - static_cast<float>(texels[j * full + i])));
      }
      if (worst > limit) return worst;
    }
    return worst;
  }

  // False when no m x m level at all can be within `limit` of the texels, by a test far cheaper
  // than fitting one (most visible textures are Monte Carlo noise, and fail it within a row or
  // two). Along a row, a bilinear lookup is affine in i wherever i - 1, i and i + 1 read the same
  // two taps, so its second difference there is 0 (up to float rounding); texels within `limit`
  // of it have a second difference of at most 4 * limit.
  bool might_fit(const std::uint8_t* texels, float limit) const {
    const float bound = 4.f * limit + 0.01f;
    for (int j = 0; j < full; ++j) {
      const std::uint8_t* row = texels + j * full;
      for (const int i : affine_u)
        if (static_cast<float>(std::abs(row[i - 1] - 2 * row[i] + row[i + 1])) > bound) return false;
    }
    return true;
  }

  // Writes the better candidate into `out` (m * m bytes) and returns its max error, when one is
  // within `limit`; otherwise returns a value above `limit` (and `out` is not to be used). The
  // choice is the one full errors would make: a candidate within `limit` has its full error.
  float reduce(const std::uint8_t* texels, std::uint8_t* out, float limit) {
    if (!might_fit(texels, limit)) return limit + 1.f;
    box_filter(texels, full, m, box.data());
    for (int j = 0; j < full; ++j)
      for (int a = 0; a < m; ++a) {
        float sum = 0;
        for (int i = 0; i < full; ++i) sum += static_cast<float>(texels[j * full + i]) * pu[static_cast<std::size_t>(a * full + i)];
        g[static_cast<std::size_t>(j * m + a)] = sum;
      }
    for (int b = 0; b < m; ++b)
      for (int a = 0; a < m; ++a) {
        float sum = 0;
        for (int j = 0; j < full; ++j) sum += pv[static_cast<std::size_t>(b * full + j)] * g[static_cast<std::size_t>(j * m + a)];
        fit[static_cast<std::size_t>(b * m + a)] = static_cast<std::uint8_t>(std::clamp(std::round(sum), 0.f, 255.f));
      }
    const float box_error = max_error(box.data(), texels, limit), fit_error = max_error(fit.data(), texels, limit);
    const bool use_fit = fit_error < box_error;
    std::copy_n(use_fit ? fit.data() : box.data(), m * m, out);
    return use_fit ? fit_error : box_error;
  }
};

// Per chunk of rows: their 8-bit texels and chosen levels, filled in parallel and then appended
// in order; one Reducer per thread (its buffers are scratch).
struct TextureSet::Builder::Staging {
  std::vector<std::uint8_t> texels;  // rows x texels_per_row; a row's first res^2 bytes are its level
  std::vector<std::uint8_t> level;   // per row: the resolution chosen
  std::vector<std::uint16_t> ao_bits, light_bits;  // float rows rounded to half
  std::unique_ptr<tbb::enumerable_thread_specific<Reducer>> reducers;
};
TextureSet::Builder::Builder(int resolution, std::size_t count, float gamma, float ao_max, int tolerance, TextureStorage storage)
    : resolution_(resolution), count_(count), tolerance_(tolerance),
      compact_(storage == TextureStorage::kCompact ? compact_resolution_for(resolution) : 0), use_codebook_(storage == TextureStorage::kCodebook),
      staging_(std::make_unique<Staging>()),
      building_(std::make_unique<TextureSet>()) {
  VICINITY_CHECK(resolution >= 1 && resolution <= 255);
  const float inv_gamma = gamma > 0.f ? 1.f / gamma : 1.f;
  // The maximum is rounded like the texels, so the brightest half value is 255 exactly (a value
  // beyond half's range keeps its float: then nothing reaches it anyway).
  const float ao_max_half = static_cast<float>(half(ao_max));
  if (std::isfinite(ao_max_half)) ao_max = ao_max_half;
  // Quantise by the set's maximum after gamma; an all-zero set stays all zero.
  const float max_after_gamma = ao_max > 0.f ? std::pow(ao_max, inv_gamma) : 0.f;
  gamma_ = gamma > 0.f ? gamma : 1.f;
  quantised_ao_max_ = ao_max;
  const float scale = max_after_gamma > 0.f ? 255.f / max_after_gamma : 0.f;
  ao_table_.resize(std::size_t{1} << 16);
  for (std::size_t bits = 0; bits < ao_table_.size(); ++bits) {
    // The sign bit is a file's inside flag: the value is the magnitude. NaN -> 0.
    const float value = std::max(0.f, std::abs(half_value(static_cast<std::uint16_t>(bits))));
    ao_table_[bits] = static_cast<std::uint8_t>(std::min(255.f, std::pow(value, inv_gamma) * scale + 0.5f));
  }
  TextureSet& set = *building_;
  set.resolution_ = resolution;
  set.reduced_resolution_ = resolution % 4 == 0 && resolution >= 16 ? resolution / 4 : 0;
  set.compact_resolution_ = compact_resolution_for(resolution);
  // The largest block (at most 256 particles) whose offsets within it fit 16 bits.
  texels_per_row_ = static_cast<std::size_t>(resolution) * static_cast<std::size_t>(resolution);
  set.block_shift_ = 0;
  while (set.block_shift_ < 8 && ((std::size_t{2} << set.block_shift_) - 1) * texels_per_row_ <= 65535u) ++set.block_shift_;
  set.resolution_of_.reserve(count);
  set.relative_.reserve(count);
  set.block_base_.reserve((count >> set.block_shift_) + 1);
  if (set.reduced_resolution_ > 0 && tolerance > 0) {
    reducer_ = std::make_unique<Reducer>(resolution, set.reduced_resolution_);
    staging_->reducers = std::make_unique<tbb::enumerable_thread_specific<Reducer>>(*reducer_);
  }
}

TextureSet::Builder::~Builder() = default;
TextureSet::Builder::Builder(Builder&&) noexcept = default;

// Starts the next particle of `set`: a new block (and slab) when it begins one. Returns where its
// texels go.
std::uint8_t* TextureSet::Builder::start_particle(TextureSet& set) {
  const std::size_t k = set.resolution_of_.size();
  if ((k & ((std::size_t{1} << set.block_shift_) - 1)) == 0) {
    // A block never spans two slabs: start a new one when the rest of this one might not hold it.
    const std::size_t block_bytes = std::min(std::size_t{1} << set.block_shift_, count_ - k) * texels_per_row_;
    if (set.slabs_.empty() || set.slab_size_ - set.slab_used_ < block_bytes) {
      // No larger than what the remaining particles could need (a small set gets a small slab).
      const std::size_t size = std::max(block_bytes, std::min(kSlabBytes, (count_ - k) * texels_per_row_));
      set.slabs_.push_back(std::make_unique_for_overwrite<std::uint8_t[]>(size));
      set.slab_size_ = size;
      set.slab_used_ = 0;
      set.slab_bytes_ += size;
      set.last_slab_first_block_ = set.block_base_.size();
    }
    set.block_base_.push_back(set.slabs_.back().get() + set.slab_used_);
  }
  return set.slabs_.back().get() + set.slab_used_;
}

void TextureSet::Builder::push(TextureSet& set, const std::uint8_t* texels, int res) {
  const std::size_t bytes = static_cast<std::size_t>(res) * static_cast<std::size_t>(res);
  std::uint8_t* const at = start_particle(set);
  set.relative_.push_back(static_cast<std::uint16_t>(at - set.block_base_.back()));
  set.resolution_of_.push_back(static_cast<std::uint8_t>(res));
  std::memcpy(at, texels, bytes);
  set.slab_used_ += bytes;
  if (res == 1) ++set.counts_.one;
  else if (res == resolution_) ++set.counts_.full;
  else if (res == set.compact_resolution_) ++set.counts_.compact;
  else ++set.counts_.reduced;
}

void TextureSet::Builder::push_codeword(TextureSet& set, std::uint16_t word) {
  start_particle(set);
  set.relative_.push_back(word);
  set.resolution_of_.push_back(0);
  ++set.counts_.codeword;
}

// kCodebook storage: the set as streamed (its full-resolution particles as baked) again, with
// those that fit a codeword as that codeword and the rest at the reduced level where it fits the
// compact one, else at the compact level (at full resolution where the resolution has none).
TextureSet TextureSet::Builder::with_codebook(TextureSet& full) {
  std::vector<const std::uint8_t*> candidates;
  for (std::size_t k = 0; k < full.size(); ++k)
    if (full.resolution_of_[k] == resolution_) candidates.push_back(full.texels(k));
  const std::array<float, 256> noise = texture_codebook::texel_noise(samples_, gamma_, quantised_ao_max_);
  const texture_codebook::Codebook book = texture_codebook::build_codebook(candidates, static_cast<int>(texels_per_row_), noise);
  TextureSet set;
  set.resolution_ = full.resolution_;
  set.reduced_resolution_ = full.reduced_resolution_;
  set.compact_resolution_ = full.compact_resolution_;
  set.block_shift_ = full.block_shift_;
  set.resolution_of_.reserve(full.size());
  set.relative_.reserve(full.size());
  set.block_base_.reserve(full.block_base_.size());
  const int compact = set.compact_resolution_, reduced = set.reduced_resolution_;
  std::vector<std::uint8_t> box(static_cast<std::size_t>(compact * compact)), box4(static_cast<std::size_t>(reduced * reduced));
  std::size_t candidate = 0;
  for (std::size_t k = 0; k < full.size(); ++k) {
    const int res = full.resolution_of_[k];
    const std::uint8_t* t = full.texels(k);
    if (res != resolution_) {
      push(set, t, res);
      continue;
    }
    if (const std::int32_t word = book.word_of[candidate++]; word >= 0) {
      push_codeword(set, static_cast<std::uint16_t>(word));
    } else if (compact > 0) {
      box_filter(t, resolution_, compact, box.data());
      if (reduced > 0) {
        box_filter(t, resolution_, reduced, box4.data());
        if (texture_codebook::reduced_fits(box.data(), compact, box4.data(), reduced, noise)) {
          push(set, box4.data(), reduced);
          continue;
        }
      }
      push(set, box.data(), compact);
    } else {
      push(set, t, res);
    }
  }
  set.codebook_ = book.words;
  set.has_light_ = full.has_light_;
  set.light_max_ = full.light_max_;
  set.light_texels_ = std::move(full.light_texels_);
  return set;
}

void TextureSet::Builder::enable_light(float light_max) {
  VICINITY_CHECK(building_->resolution_of_.empty());
  TextureSet& set = *building_;
  set.has_light_ = true;
  set.light_max_ = std::isfinite(light_max) && light_max > 0.f ? light_max : 0.f;
  const float light_scale = set.light_max_ > 0.f ? 255.f / set.light_max_ : 0.f;  // an all-dark light stays 0
  light_table_.resize(std::size_t{1} << 16);
  for (std::size_t bits = 0; bits < light_table_.size(); ++bits) {
    // Linear, no gamma (direct light); NaN -> 0, beyond the maximum (infinities) -> 255.
    const float value = half_value(static_cast<std::uint16_t>(bits));
    light_table_[bits] = static_cast<std::uint8_t>(std::min(255.f, std::max(0.f, value) * light_scale + 0.5f));
  }
  set.light_texels_.reserve(count_ * texels_per_row_);
}

void TextureSet::Builder::add_rows(std::span<const float> ao, std::span<const float> light) {
  VICINITY_CHECK(building_->has_light_);
  VICINITY_CHECK_EQ(light.size(), ao.size());
  Staging& st = *staging_;
  st.ao_bits.resize(ao.size());
  st.light_bits.resize(light.size());
  for (std::size_t k = 0; k < ao.size(); ++k) st.ao_bits[k] = half(ao[k]).bits();
  for (std::size_t k = 0; k < light.size(); ++k) st.light_bits[k] = half(light[k]).bits();
  add_half_rows(st.ao_bits, st.light_bits);
}

void TextureSet::Builder::add_rows(std::span<const float> ao) {
  VICINITY_CHECK(!building_->has_light_);
  Staging& st = *staging_;
  st.ao_bits.resize(ao.size());
  for (std::size_t k = 0; k < ao.size(); ++k) st.ao_bits[k] = half(ao[k]).bits();
  add_half_rows(st.ao_bits);
}

void TextureSet::Builder::add_half_rows(std::span<const std::uint16_t> ao, std::span<const std::uint16_t> light) {
  VICINITY_CHECK_EQ(ao.size() % texels_per_row_, 0u);
  VICINITY_CHECK_EQ(light.size(), building_->has_light_ ? ao.size() : 0u);
  // In pieces of at most 4096 rows, so the staging buffers stay bounded whatever the caller passes.
  const std::size_t rows = ao.size() / texels_per_row_;
  for (std::size_t first = 0; first < rows; first += 4096) {
    const std::size_t count = std::min<std::size_t>(4096, rows - first);
    stage_and_push(count, ao.data() + first * texels_per_row_,
                   light.empty() ? nullptr : light.data() + first * texels_per_row_);
  }
}

void TextureSet::Builder::stage_and_push(std::size_t rows, const std::uint16_t* ao_bits, const std::uint16_t* light_bits) {
  TextureSet& set = *building_;
  VICINITY_CHECK_LE(set.resolution_of_.size() + rows, count_);
  Staging& st = *staging_;
  const std::size_t texels = texels_per_row_;
  st.texels.resize(rows * texels);
  st.level.resize(rows);
  std::uint8_t* light_out = nullptr;
  if (light_bits) {
    const std::size_t at = set.light_texels_.size();
    set.light_texels_.resize(at + rows * texels);  // within the reserve: no reallocation
    light_out = set.light_texels_.data() + at;
  }
  const std::uint8_t* const table = ao_table_.data();
  const int tolerance = tolerance_;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rows, 64), [&](const tbb::blocked_range<std::size_t>& range) {
    Reducer* reducer = st.reducers ? &st.reducers->local() : nullptr;
    for (std::size_t r = range.begin(); r != range.end(); ++r) {
      std::uint8_t* const q = st.texels.data() + r * texels;
      const std::uint16_t* const bits = ao_bits + r * texels;
      int lo = 255, hi = 0;
      // A row of one value (a buried particle's zeros: most of a dense scene's rows) needs no
      // table lookup per texel; the comparison vectorises, the table's 64 KiB do not. The sign
      // bit (a file's inside flag) is not part of the value.
      if (std::all_of(bits + 1, bits + texels, [first = bits[0] & 0x7fffu](std::uint16_t b) { return (b & 0x7fffu) == first; })) {
        std::memset(q, table[bits[0]], texels);
        lo = hi = table[bits[0]];
      } else {
        for (std::size_t k = 0; k < texels; ++k) {
          q[k] = table[bits[k]];
          lo = std::min(lo, static_cast<int>(q[k]));
          hi = std::max(hi, static_cast<int>(q[k]));
        }
      }
      if (light_out)
        for (std::size_t k = 0; k < texels; ++k) light_out[r * texels + k] = light_table_[light_bits[r * texels + k]];
      // One value: the midrange, the least max error (ceil((hi - lo) / 2)) a constant can have.
      const int mid = (lo + hi + 1) / 2;
      if (tolerance >= 0 && std::max(hi - mid, mid - lo) <= tolerance) {
        q[0] = static_cast<std::uint8_t>(mid);
        st.level[r] = 1;
      } else if (reducer && reducer->reduce(q, reducer->chosen.data(), static_cast<float>(tolerance)) <= static_cast<float>(tolerance)) {
        std::copy(reducer->chosen.begin(), reducer->chosen.end(), q);
        st.level[r] = static_cast<std::uint8_t>(reducer->m);
      } else if (compact_ > 0) {
        box_filter(q, resolution_, compact_, q);  // over the row's first compact^2 bytes
        st.level[r] = static_cast<std::uint8_t>(compact_);
      } else {
        st.level[r] = static_cast<std::uint8_t>(resolution_);
      }
    }
  });
  for (std::size_t r = 0; r < rows; ++r) push(set, st.texels.data() + r * texels, st.level[r]);
}

TextureSet TextureSet::Builder::finish() && {
  VICINITY_CHECK_EQ(building_->resolution_of_.size(), count_);
  if (building_->has_light_) VICINITY_CHECK_EQ(building_->light_texels_.size(), count_ * texels_per_row_);
  if (use_codebook_) *building_ = with_codebook(*building_);
  TextureSet& set = *building_;
  if (set.block_base_.empty()) set.block_base_.push_back(nullptr);  // lookup() of an empty set is never called
  if (!set.slabs_.empty() && set.slab_used_ < set.slab_size_) {
    // The last slab down to what it holds (at most 4 MiB copied), and its blocks moved with it.
    const std::uint8_t* const old = set.slabs_.back().get();
    auto fitted = std::make_unique_for_overwrite<std::uint8_t[]>(std::max<std::size_t>(set.slab_used_, 1));
    std::memcpy(fitted.get(), old, set.slab_used_);
    for (std::size_t b = set.last_slab_first_block_; b < set.block_base_.size(); ++b)
      set.block_base_[b] = fitted.get() + (set.block_base_[b] - old);
    set.slab_bytes_ -= set.slab_size_ - std::max<std::size_t>(set.slab_used_, 1);
    set.slab_size_ = std::max<std::size_t>(set.slab_used_, 1);
    set.slabs_.back() = std::move(fitted);
  }
  return std::move(set);
}

}  // namespace vicinity
