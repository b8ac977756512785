// bench_texture_levels: compression of the textures in memory (issue 14, item 2), for
// docs/BENCHMARKS.md. For a texture file and its scene, builds the 8-bit TextureSet at every
// full resolution (tolerance -1: today's 16x16 8-bit textures, the reference) and at the
// adaptive levels' tolerances 1 to 32 (1x1 / 4x4 / 16x16 per particle, TextureSet::Builder), and
// prints one Markdown row each:
//   - bytes per visible particle: the texels and the 3 table bytes of every particle whose
//     reference texture is not all 0 (the hidden-particle probe's buried ones are 1 byte at any
//     tolerance), over their number;
//   - the lookup error against the reference at every 16x16 texel centre of the visible
//     particles, in 8-bit steps: mean, 99th percentile and max;
//   - the ambient term of a 1280x720 frame (ambient 1, no direct light, every particle one
//     colour): PSNR against the reference frame. (A level's lookup costs what a full texture's
//     does: one bilinear fetch at the particle's own resolution, so frame times are not compared.)
// With --versus OTHER (the same scene baked with another seed), a last row compares OTHER's
// full-resolution set with the reference the same way: the Monte Carlo noise of the bake, the
// error no compression of these textures can be judged below.
//
// With --converged REF (the same scene baked with many more samples: the AO the textures
// estimate), a second table judges candidate encodings of FILE's visible textures against REF's
// instead: FILE's own 16x16 texels, their 8x8 and 4x4 box filters (64 and 16 bytes), and a 3x3
// tent filter of them at 16x16 (what smoothing alone does), each looked up bilinearly at the
// 16x16 texel centres like the renderer does. A third table loads FILE every way the renderer can
// (TextureStorage full, compact and codebook, tolerance 1) and compares the ambient term of a
// frame with the converged bake's frame, and the frame times; then the per-particle noise test
// (not built) and the codebook's fit limit varied.
//
// Usage: bench_texture_levels FILE SCENE [--threads N] [--versus OTHER] [--converged REF]
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "base/InputError.h"
#include "render/Camera.h"
#include "render/Renderer.h"
#include "scene/Crop.h"
#include "scene/Loader.h"
#include "textures/Bilinear.h"
#include "textures/TextureCodebook.h"
#include "textures/TextureFile.h"
#include "textures/TextureSet.h"
#include "trace/SphereBvh.h"

namespace vicinity {
namespace {

TextureSet build(const std::string& path, const TextureFileInfo& info, int tolerance, TextureStorage storage = TextureStorage::kFull) {
  TextureSet::Builder builder(info.resolution, info.particles, info.gamma, info.ao_max, tolerance, storage);
  builder.set_bake_samples(info.samples);
  read_texture_half_chunks(path, 4096, [&](const TextureHalfRows& rows) { builder.add_half_rows(rows.ao); });
  return std::move(builder).finish();
}

std::vector<std::uint8_t> render_ambient(const SphereBvh& bvh, const CameraParams& camera, const TextureSet& set, int threads) {
  RenderSettings settings;
  settings.shading.textures = &set;
  settings.shading.ambient = 1.f;
  settings.shading.diffuse = 0.f;
  Frame frame;
  tbb::task_arena(threads).execute([&] { frame = Renderer().render(bvh, camera, settings); });
  return std::move(frame.rgb);
}

double psnr(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  double sq = 0;
  for (std::size_t k = 0; k < a.size(); ++k) sq += (double(a[k]) - b[k]) * (double(a[k]) - b[k]);
  if (sq == 0) return INFINITY;
  return 10 * std::log10(255.0 * 255.0 / (sq / static_cast<double>(a.size())));
}

// Lookup errors in 8-bit steps: their mean, 99th percentile (to 1/16 step) and maximum.
class ErrorStats {
 public:
  void add(double steps) {
    sum_ += steps;
    worst_ = std::max(worst_, steps);
    ++histogram_[std::min<std::size_t>(histogram_.size() - 1, static_cast<std::size_t>(std::lround(steps * 16)))];
    ++count_;
  }
  double mean() const { return sum_ / static_cast<double>(std::max<std::size_t>(count_, 1)); }
  double max() const { return worst_; }
  double p99() const {
    std::size_t seen = 0, bin = 0;
    while (bin < histogram_.size() && (seen += histogram_[bin]) < count_ - count_ / 100) ++bin;
    return static_cast<double>(bin) / 16.0;
  }

 private:
  std::vector<std::uint32_t> histogram_ = std::vector<std::uint32_t>(256 * 16 + 1, 0);  // 1/16 steps
  double sum_ = 0, worst_ = 0;
  std::size_t count_ = 0;
};

// Whether particle k of `set` shows any AO: not a buried one (all 0 at whatever level it is stored).
bool visible_in(const TextureSet& set, std::size_t k) {
  const std::uint8_t* t = set.texels(k);
  const int r = set.resolution_of(k);
  return std::any_of(t, t + r * r, [](std::uint8_t v) { return v != 0; });
}

// FILE's visible textures, encoded several ways, against the converged AO of REF.
void against_converged(const std::string& path, const TextureFileInfo& info, const std::string& converged_path) {
  const TextureFileInfo ref_info = read_texture_info(converged_path);
  const int res = info.resolution;
  if (ref_info.particles != info.particles || ref_info.resolution != res || res % 4 != 0)
    throw InputError(converged_path + ": not a bake of the same particles at the same resolution (a multiple of 4)");
  const TextureSet baked = build(path, info, -1), converged = build(converged_path, ref_info, -1);
  const int texels = res * res;
  struct Candidate {
    const char* name;
    int res;    // stored resolution
    int bytes;  // per particle, with the 3 table bytes
    std::vector<std::uint8_t> texels;  // per visible particle, res^2 each
  };
  std::vector<Candidate> candidates = {{"16x16 as baked", res, texels + 3, {}},
                                       {"8x8 box filter", res / 2, texels / 4 + 3, {}},
                                       {"4x4 box filter", res / 4, texels / 16 + 3, {}},
                                       {"16x16, 3x3 tent filter", res, texels + 3, {}}};
  std::vector<std::size_t> visible;
  for (std::size_t k = 0; k < baked.size(); ++k)
    if (visible_in(converged, k)) visible.push_back(k);
  for (const std::size_t k : visible) {
    const std::uint8_t* t = baked.texels(k);
    candidates[0].texels.insert(candidates[0].texels.end(), t, t + texels);
    for (int c : {1, 2}) {
      const int r = candidates[static_cast<std::size_t>(c)].res, f = res / r;
      for (int b = 0; b < r; ++b)
        for (int a = 0; a < r; ++a) {
          int sum = 0;
          for (int j = b * f; j < (b + 1) * f; ++j)
            for (int i = a * f; i < (a + 1) * f; ++i) sum += t[j * res + i];
          candidates[static_cast<std::size_t>(c)].texels.push_back(static_cast<std::uint8_t>((sum + f * f / 2) / (f * f)));
        }
    }
    for (int j = 0; j < res; ++j)
      for (int i = 0; i < res; ++i) {
        int sum = 0, weight = 0;
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int jj = std::clamp(j + dj, 0, res - 1), ii = (i + di + res) % res;  // clamped in v, wrapped in u
            const int w = (2 - std::abs(di)) * (2 - std::abs(dj));
            sum += w * t[jj * res + ii];
            weight += w;
          }
        candidates[3].texels.push_back(static_cast<std::uint8_t>((sum + weight / 2) / weight));
      }
  }
  std::printf("against the converged AO of %s (%zu visible particles):\n\n", converged_path.c_str(), visible.size());
  std::printf("| encoding of the S = %d textures | bytes / visible particle | mean error (steps) | p99 | max |\n|---|---|---|---|---|\n",
              info.samples);
  for (const Candidate& c : candidates) {
    ErrorStats errors;
    for (std::size_t n = 0; n < visible.size(); ++n) {
      const std::uint8_t* stored = c.texels.data() + n * static_cast<std::size_t>(c.res * c.res);
      for (int j = 0; j < res; ++j)
        for (int i = 0; i < res; ++i) {
          const float u = (static_cast<float>(i) + 0.5f) / static_cast<float>(res), v = (static_cast<float>(j) + 0.5f) / static_cast<float>(res);
          const float value = bilinear::lookup_with([&](int q) { return stored[q]; }, c.res, u, v);
          errors.add(std::abs(static_cast<double>(value) - 255.0 * converged.lookup(visible[n], u, v)));
        }
    }
    std::printf("| %s | %d | %.3f | %.2f | %.2f |\n", c.name, c.bytes, errors.mean(), errors.p99(), errors.max());
  }
  std::printf("\n");
}

// A per-particle choice between the two storages, measured before building it: the compact
// level where every 16x16 texel is within K standard deviations of the bake's own noise of the
// 8x8 level's lookup there, else full resolution. The noise of a texel of S cosine-distributed
// rays is taken as binomial, sigma_p = sqrt(p (1 - p) / S) for its linear value p (at least
// 1/S), carried through the gamma and the 8-bit quantisation (at least 2 steps). Rows: bytes per
// visible particle, how many kept full resolution, and the ambient frame's PSNR against the
// converged bake's frame (compare with the storages' table above).
void noise_test_rows(const SphereBvh& bvh, const CameraParams& camera, const TextureFileInfo& info, const TextureSet& full_set,
                     const TextureSet& compact_set, const TextureSet& converged, const std::vector<std::uint8_t>& reference,
                     int threads) {
  std::printf("| compact where within K sigma of the noise, else full | bytes / visible particle | kept at 16x16 | frame PSNR (dB) |\n"
              "|---|---|---|---|\n");
  const int res = info.resolution, compact = res / 2;
  const double S = info.samples, gamma = info.gamma, m = info.ao_max;
  for (const double K : {2.5, 3.0, 3.5, 4.0, 5.0}) {
    std::vector<std::uint8_t> table(full_set.size());
    std::vector<std::uint8_t> texels;
    std::size_t bytes = 0, visible = 0, kept = 0;
    for (std::size_t k = 0; k < full_set.size(); ++k) {
      const int r = full_set.resolution_of(k);
      const std::uint8_t* t = full_set.texels(k);
      int level = r;
      if (r == res) {
        const std::uint8_t* c = compact_set.texels(k);
        double worst = 0;
        for (int j = 0; j < res; ++j)
          for (int q = 0; q < res; ++q) {
            const float u = (q + 0.5f) / res, v = (j + 0.5f) / res;
            const double value = bilinear::lookup_with([&](int x) { return c[x]; }, compact, u, v);
            const double tv = t[j * res + q];
            const double p = std::max(m * std::pow(tv / 255.0, gamma), 1.0 / S);
            const double sp = std::sqrt(std::max(p * (1 - p), 1.0 / S) / S);
            const double sv = 255.0 / gamma * std::pow(m, -1.0 / gamma) * std::pow(p, 1.0 / gamma - 1) * sp;
            worst = std::max(worst, std::abs(value - tv) / std::max(sv, 2.0));
          }
        level = worst > K ? res : compact;
        kept += level == res;
      }
      const std::uint8_t* src = level == compact ? compact_set.texels(k) : t;
      texels.insert(texels.end(), src, src + level * level);
      table[k] = static_cast<std::uint8_t>(level);
      if (visible_in(converged, k)) {
        bytes += static_cast<std::size_t>(level * level) + 3;
        ++visible;
      }
    }
    auto flat = std::make_unique_for_overwrite<std::uint8_t[]>(texels.size());
    std::copy(texels.begin(), texels.end(), flat.get());
    const TextureSet set = TextureSet::from_flat("noise test", res, table, std::move(flat), texels.size(), 0.f, {});
    const std::vector<std::uint8_t> frame = render_ambient(bvh, camera, set, threads);
    std::printf("| K = %.1f | %.1f | %zu | %.2f |\n", K, double(bytes) / double(std::max<std::size_t>(visible, 1)), kept,
                psnr(frame, reference));
  }
  std::printf("\n");
}

// Codebook storage's codeword fit limit (TextureCodebook.h), measured: the codebook of the
// full-resolution textures built at each limit X, each such particle a codeword where it fits
// one, else at the reduced level where that fits the compact one, else compact, as the storage
// does. Bytes per visible particle include the codebook.
void codebook_rows(const SphereBvh& bvh, const CameraParams& camera, const TextureFileInfo& info, const TextureSet& full_set,
                   const TextureSet& compact_set, const TextureSet& converged, const std::vector<std::uint8_t>& reference, int threads) {
  const int res = info.resolution, n_texels = res * res;
  std::vector<const std::uint8_t*> candidates;
  for (std::size_t k = 0; k < full_set.size(); ++k)
    if (full_set.resolution_of(k) == res) candidates.push_back(full_set.texels(k));
  const std::array<float, 256> noise = texture_codebook::texel_noise(info.samples, info.gamma, info.ao_max);
  std::printf("| codebook storage at fit limit X (kCodewordFit = %.2f) | bytes / visible particle | codewords kept | "
              "particles as codewords | frame PSNR (dB) |\n|---|---|---|---|---|\n",
              static_cast<double>(texture_codebook::kCodewordFit));
  for (const float X : {0.5f, 0.75f, 1.0f, 1.5f}) {
    texture_codebook::Codebook book;
    tbb::task_arena(threads).execute([&] { book = texture_codebook::build_codebook(candidates, n_texels, noise, X); });
    std::vector<std::uint8_t> table(full_set.size()), texels, box4;
    std::size_t bytes = book.words.size(), visible = 0, as_words = 0, candidate = 0;
    for (std::size_t p = 0; p < full_set.size(); ++p) {
      int level = full_set.resolution_of(p);
      const std::uint8_t* src = full_set.texels(p);
      std::size_t stored = static_cast<std::size_t>(level * level);
      if (level == res) {
        if (const std::int32_t word = book.word_of[candidate++]; word >= 0) {
          src = book.words.data() + static_cast<std::size_t>(word) * static_cast<std::size_t>(n_texels);  // drawn at 16x16: the same lookups
          stored = 0;
          ++as_words;
        } else {
          level = compact_set.resolution_of(p);
          src = compact_set.texels(p);
          const int reduced = full_set.reduced_resolution(), f = reduced > 0 ? res / reduced : 1;
          box4.assign(static_cast<std::size_t>(reduced * reduced), 0);
          for (int b = 0; b < reduced; ++b)
            for (int a = 0; a < reduced; ++a) {
              int sum = 0;
              for (int j = b * f; j < (b + 1) * f; ++j)
                for (int i = a * f; i < (a + 1) * f; ++i) sum += full_set.texels(p)[j * res + i];
              box4[static_cast<std::size_t>(b * reduced + a)] = static_cast<std::uint8_t>((sum + f * f / 2) / (f * f));
            }
          if (reduced > 0 && texture_codebook::reduced_fits(src, level, box4.data(), reduced, noise)) {
            level = reduced;
            src = box4.data();
          }
          stored = static_cast<std::size_t>(level * level);
        }
      }
      texels.insert(texels.end(), src, src + level * level);
      table[p] = static_cast<std::uint8_t>(level);
      if (visible_in(converged, p)) {
        bytes += stored + 3;
        ++visible;
      }
    }
    auto flat = std::make_unique_for_overwrite<std::uint8_t[]>(texels.size());
    std::copy(texels.begin(), texels.end(), flat.get());
    const TextureSet set = TextureSet::from_flat("codebook", res, table, std::move(flat), texels.size(), 0.f, {});
    std::printf("| X = %.2f | %.1f | %zu | %zu | %.2f |\n", static_cast<double>(X), double(bytes) / double(std::max<std::size_t>(visible, 1)),
                book.words.size() / static_cast<std::size_t>(n_texels), as_words, psnr(render_ambient(bvh, camera, set, threads), reference));
  }
  std::printf("\n");
}

// The two storages as loaded (TextureStorage, at the default tolerance 1): bytes per visible
// particle, the ambient term of a 1280x720 frame against the converged bake's frame (PSNR, and
// RMSE in 8-bit steps over the pixels that show particles) and the frame's render time (median of
// 11, the same view, tracing included: what a session pays per frame with AO; the two storages'
// renders alternate, so a drift of the machine's speed affects both alike).
void storage_against_converged(const SphereBvh& bvh, const CameraParams& camera, const std::string& path, const TextureFileInfo& info,
                               const std::string& converged_path, int threads) {
  const TextureSet converged = build(converged_path, read_texture_info(converged_path), 1, TextureStorage::kFull);
  const std::vector<std::uint8_t> reference = render_ambient(bvh, camera, converged, threads);
  std::printf("the storages as loaded (tolerance 1) against the converged bake's frame:\n\n");
  std::printf("| storage | bytes / visible particle | visible at 1 / 4x4 / 8x8 / 16x16 / codeword | frame PSNR (dB) | frame RMSE (steps) | "
              "frame time (ms, median of 11) |\n|---|---|---|---|---|---|\n");
  const TextureSet full_set = build(path, info, 1, TextureStorage::kFull), compact_set = build(path, info, 1, TextureStorage::kCompact);
  const auto t0 = std::chrono::steady_clock::now();
  const TextureSet codebook_set = build(path, info, 1, TextureStorage::kCodebook);
  const double codebook_build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const TextureSet* sets[3] = {&full_set, &compact_set, &codebook_set};
  std::vector<double> ms[3];  // full, compact, codebook
  tbb::task_arena(threads).execute([&] {
    Renderer renderer;
    RenderSettings settings;
    settings.shading.ambient = 1.f;
    settings.shading.diffuse = 0.f;
    for (int k = 0; k < 11; ++k)
      for (const int s : {0, 1, 2}) {
        settings.shading.textures = sets[s];
        ms[s].push_back(renderer.render(bvh, camera, settings).timings.total_ms);
      }
  });
  for (std::vector<double>& m : ms) std::sort(m.begin(), m.end());
  for (const TextureStorage storage : {TextureStorage::kFull, TextureStorage::kCompact, TextureStorage::kCodebook}) {
    const int s = static_cast<int>(storage);
    const TextureSet& set = *sets[s];
    std::size_t bytes = set.codebook().size(), visible = 0, at[5] = {0, 0, 0, 0, 0};
    for (std::size_t k = 0; k < set.size(); ++k) {
      if (!visible_in(converged, k)) continue;  // buried
      const int r = set.is_codeword(k) ? 0 : set.resolution_of(k);
      bytes += static_cast<std::size_t>(r * r) + 3;
      ++visible;
      ++at[r == 0 ? 4 : r == 1 ? 0 : r == set.reduced_resolution() ? 1 : r == set.compact_resolution() ? 2 : 3];
    }
    const std::vector<std::uint8_t> frame = render_ambient(bvh, camera, set, threads);
    double sq = 0;
    std::size_t shown = 0;
    for (std::size_t p = 0; p + 2 < frame.size(); p += 3) {
      if (reference[p] == reference[0] && reference[p + 1] == reference[1] && reference[p + 2] == reference[2]) continue;  // background
      for (int c = 0; c < 3; ++c) sq += (double(frame[p + c]) - reference[p + c]) * (double(frame[p + c]) - reference[p + c]);
      shown += 3;
    }
    const double median_ms = ms[s][5];
    std::printf("| %s | %.1f | %zu / %zu / %zu / %zu / %zu | %.2f | %.2f | %.1f (%.3fx) |\n", to_string(storage),
                static_cast<double>(bytes) / static_cast<double>(std::max<std::size_t>(visible, 1)), at[0], at[1], at[2], at[3], at[4],
                psnr(frame, reference), std::sqrt(sq / static_cast<double>(std::max<std::size_t>(shown, 1))), median_ms, median_ms / ms[0][5]);
  }
  std::printf("\n(the codebook set, %zu codewords (%zu bytes, counted above), built in %.3f s: the decode and the codebook)\n\n",
              codebook_set.codebook().size() / static_cast<std::size_t>(info.resolution * info.resolution), codebook_set.codebook().size(),
              codebook_build_s);
  noise_test_rows(bvh, camera, info, full_set, compact_set, converged, reference, threads);
  codebook_rows(bvh, camera, info, full_set, compact_set, converged, reference, threads);
}

int run(const std::string& path, const std::string& scene_path, int threads, const std::string& versus, const std::string& converged) {
  const TextureFileInfo info = read_texture_info(path);
  const Scene scene = load_scene(scene_path);
  EmbreeDevice device;
  std::unique_ptr<SphereBvh> bvh;
  tbb::task_arena(threads).execute([&] { bvh = std::make_unique<SphereBvh>(device, scene, select(scene, Crop{})); });
  const Bounds3d bounds(Vec3d(bvh->local_bounds().lo) + scene.origin(), Vec3d(bvh->local_bounds().hi) + scene.origin());
  const CameraParams camera = CameraParams::framing(bounds, 1280.0 / 720.0);

  const int res = info.resolution;
  const TextureSet reference = build(path, info, -1);
  std::vector<std::uint8_t> visible(reference.size(), 0);
  std::size_t visible_count = 0;
  for (std::size_t k = 0; k < reference.size(); ++k) {
    visible[k] = visible_in(reference, k);
    visible_count += visible[k];
  }
  const std::vector<std::uint8_t> reference_frame = render_ambient(*bvh, camera, reference, threads);
  std::printf("%s: %zu particles, %zu visible (texture not all 0), %dx%d\n\n", path.c_str(), reference.size(), visible_count, res, res);
  std::printf("| tolerance | bytes / visible particle | visible at 1 / 4x4 / 16x16 | mean error (steps) | p99 | max | "
              "frame PSNR (dB) |\n|---|---|---|---|---|---|---|\n");
  const auto row = [&](const std::string& what, const TextureSet& set, const std::vector<std::uint8_t>& frame) {
    std::size_t bytes = 0;
    ErrorStats errors;
    std::size_t at[3] = {0, 0, 0};
    for (std::size_t k = 0; k < set.size(); ++k) {
      if (!visible[k]) continue;
      const int r = set.resolution_of(k);
      bytes += static_cast<std::size_t>(r * r) + 3;
      ++at[r == 1 ? 0 : r == res ? 2 : 1];
      for (int j = 0; j < res; ++j)
        for (int i = 0; i < res; ++i) {
          const float u = (static_cast<float>(i) + 0.5f) / static_cast<float>(res), v = (static_cast<float>(j) + 0.5f) / static_cast<float>(res);
          errors.add(255.0 * std::abs(static_cast<double>(set.lookup(k, u, v)) - reference.lookup(k, u, v)));
        }
    }
    std::printf("| %s | %.1f | %zu / %zu / %zu | %.3f | %.2f | %.2f | %.1f |\n", what.c_str(),
                static_cast<double>(bytes) / static_cast<double>(std::max<std::size_t>(visible_count, 1)), at[0], at[1], at[2],
                errors.mean(), errors.p99(), errors.max(), psnr(frame, reference_frame));
  };
  row("-1 (reference)", reference, reference_frame);
  for (int tolerance : {1, 2, 4, 8, 16, 32}) {
    const TextureSet set = build(path, info, tolerance);
    row(std::to_string(tolerance), set, render_ambient(*bvh, camera, set, threads));
  }
  if (!versus.empty()) {
    const TextureFileInfo other_info = read_texture_info(versus);
    if (other_info.particles != info.particles || other_info.resolution != res)
      throw InputError(versus + ": not a bake of the same particles at the same resolution");
    const TextureSet other = build(versus, other_info, -1);
    row("-1, another seed", other, render_ambient(*bvh, camera, other, threads));
  }
  std::printf("\n");
  if (!converged.empty()) {
    against_converged(path, info, converged);
    storage_against_converged(*bvh, camera, path, info, converged, threads);
  }
  return 0;
}

}  // namespace
}  // namespace vicinity

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_texture_levels FILE SCENE [--threads N] [--versus OTHER] [--converged REF]\n");
    return 2;
  }
  int threads = 2;
  std::string versus, converged;
  for (int i = 3; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--threads") == 0) threads = std::atoi(argv[i + 1]);
    else if (std::strcmp(argv[i], "--versus") == 0) versus = argv[i + 1];
    else if (std::strcmp(argv[i], "--converged") == 0) converged = argv[i + 1];
  }
  try {
    return vicinity::run(argv[1], argv[2], threads, versus, converged);
  } catch (const vicinity::InputError& e) {
    std::fprintf(stderr, "bench_texture_levels: %s\n", e.what());
    return 1;
  }
}
