// TextureCodebook: the per-scene codebook of TextureStorage::kCodebook. Many particles of a scene
// have the same neighbourhood up to the bake's Monte Carlo noise (every interior site of a lattice,
// the molecules of a crystal), so their textures are one texture plus noise. k-means over the
// scene's full-resolution 8-bit textures finds such shared textures (codewords); a particle whose
// texels fit its codeword within the bake's own noise is stored as the codeword's index, and
// rendering it looks the codeword up. Averaging the members' textures averages their noise
// away, so the codeword is closer to the converged AO than the particle's own texels
// (docs/BENCHMARKS.md, "Compression in memory: a per-scene codebook").
//
// The noise model: a texel of S rays has the binomial deviation sqrt(p (1 - p) / S) of its linear
// mean visibility p (at least 1/S; jittered rays are stratified, so the true noise is smaller),
// carried through the set's gamma and quantisation, and at least 2 steps. A texture fits a
// codeword when the mean over its texels of ((texel - codeword) / sigma(texel))^2 is at most
// kCodewordFit. A texture that fits no codeword is stored at the compact level (its 2 x 2 box
// filter), or at the reduced level (its 4 x 4 box filter) where that level's lookups at the compact
// level's texel centres fit the compact texels within half the noise (a 2 x 2 box has half a
// texel's deviation): the mean squared z at most kReducedFit. Judging the 4 x 4 level against the
// less noisy 8 x 8 one, rather than the texels, tells a smooth texture from a noisy one.
// Internal to the textures module.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace vicinity::texture_codebook {

// The fit limit above: at most 1 would be a codeword as close as the texture's own expected noise;
// 0.75 (the stratified rays' noise being smaller than the model's) is the largest limit that kept
// every scene measured at least as close to the converged AO as its baked textures.
inline constexpr float kCodewordFit = 0.75f;
inline constexpr float kReducedFit = 1.f;
inline constexpr int kMaxWords = 256;
// The fewest textures a codeword must fit to be kept: below that its texels cost more than the
// compact textures it would replace.
inline constexpr std::size_t kMinMembers = 5;
// Textures k-means trains on (evenly spaced over the candidates) and its iterations: the
// training costs O(sample * words * texels * iterations) whatever the scene's size.
inline constexpr std::size_t kTrainingSample = 8192;
inline constexpr int kIterations = 10;

// sigma(v) in 8-bit steps for every stored value v of a set baked with `samples` rays per texel,
// quantised with `gamma` and `ao_max` as TextureSet::Builder does.
std::array<float, 256> texel_noise(int samples, float gamma, float ao_max);

struct Codebook {
  std::vector<std::uint8_t> words;    // words x texels, 8-bit like the set's texels
  std::vector<std::int32_t> word_of;  // per texture given: the codeword it is stored as, or -1
};

// Trains at most kMaxWords codewords (one per 16 textures) on `textures` (each `texels` bytes) by
// k-means, and assigns each texture
// the nearest one (least squares) when it fits within `noise` (above), else -1. Deterministic
// (ties to the lower index), parallel over the textures (TBB, the caller's arena).
Codebook build_codebook(std::span<const std::uint8_t* const> textures, int texels, const std::array<float, 256>& noise,
                        float fit_limit = kCodewordFit);

// Whether the reduced level `reduced` (reduced_res^2 texels) may stand for the compact level
// `compact` (compact_res^2 texels) of one texture, by the test above.
bool reduced_fits(const std::uint8_t* compact, int compact_res, const std::uint8_t* reduced, int reduced_res,
                  const std::array<float, 256>& noise, float fit_limit = kReducedFit);

}  // namespace vicinity::texture_codebook
