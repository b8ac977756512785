// TextureSet: baked vicinity shading in memory, for rendering: per particle (in the order of the
// BVH's primitives, i.e. of the crop's particles) an 8-bit texture, and a resolution table. The
// texels are linear ambient-occlusion values after the set's gamma correction, quantised by the
// set's maximum (so the brightest texel of the set is 255). lookup() is bilinear, wrapped in u and
// clamped in v, with texel centres at ((i + 0.5) / r, (j + 0.5) / r) for a particle stored at r x r.
//
// Adaptive resolution: each particle is stored at one of three levels, 1 x 1, a reduced level
// (resolution / 4, i.e. 4 x 4 for 16 x 16; only when the resolution is a multiple of 4 and at least
// 16) or full resolution: the smallest level whose lookup at every full-resolution texel centre is
// within `tolerance` 8-bit steps of the full-resolution texel (see Builder).
//
// Compact storage (TextureStorage::kCompact): a particle the levels keep at full resolution is
// stored at half resolution instead, the 2 x 2 box filter of its texels (8 x 8 for 16 x 16: 64
// bytes, a quarter), for even resolutions of at least 8. A baked texel is a Monte Carlo estimate
// (S = 49 rays at the defaults), and the box filter averages four texels' noise away faster than
// it blurs the AO where the AO is smooth; where contacts make it sharp it blurs them
// (docs/BENCHMARKS.md, "Compression in memory", measures both against converged bakes).
//
// Codebook storage (TextureStorage::kCodebook): a per-scene codebook of shared full-resolution
// textures (textures/TextureCodebook.h, k-means over the scene's own textures); a particle the
// levels keep at full resolution is stored as a codeword's 2-byte index where its texels fit the
// codeword within the bake's Monte Carlo noise, else at the reduced level where that fits the
// compact level within the noise (a smooth texture), else at the compact level. Every interior site of
// a lattice shares one neighbourhood, so there most particles become a codeword, which is also
// closer to the converged AO than their own texels (the members' noise averages out).
//
// Layout: every particle's texels back to back (r * r bytes, texel (i, j) at j * r + i) in slabs of
// at most 4 MiB that are never reallocated, so loading holds no second copy of them (a growing
// vector's last doubling held up to 3x the final size); resolution_of_ is 1 byte per particle; a
// particle's first texel is block_base_[k >> block_shift_] + relative_[k], a pointer per block of
// 2^block_shift_ particles (a block never spans two slabs) and a 16-bit offset within the block
// (block_shift_ is 8 for 16 x 16, smaller for larger textures, so the offset always fits).
// Bytes per particle at 16 x 16: 1 + 3 at one value, 16 + 3 at 4 x 4, 256 + 3 at full resolution,
// 0 + 3 as a codeword (resolution_of_ 0, relative_ the codeword's index, its texels in codebook_),
// plus 8 bytes per 256 particles (and at most 1.6% unused at the end of each slab).
//
// Quantisation starts from the value rounded to half precision (11 significant bits, what texture
// files of version 2 store): one table of 2^16 entries maps half bits to 8-bit texels, so a file's
// HALF rows need no arithmetic per texel, and float rows (older files, a live bake) give exactly
// the texels their file would. Rows are converted in parallel (TBB, the caller's arena).
//
// Baked direct light (optional, when the file has a `light` channel): a second 8-bit plane,
// always at full resolution (res * res bytes per particle, particle k at k * res * res), quantised
// by the light's own maximum with no gamma: it is direct light, linear, not a visibility to be
// brightened. Kept at full resolution because a shadow boundary or a terminator crosses almost
// every lit particle, so the adaptive levels would rarely apply to it, and the AO levels stay
// exactly as without light. lookup_light() is bilinear like lookup().
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace vicinity {

enum class TextureStorage : std::uint8_t { kFull, kCompact, kCodebook };

// "full" / "compact" / "codebook", and back (nullopt for anything else).
const char* to_string(TextureStorage storage);
std::optional<TextureStorage> texture_storage_from_name(std::string_view name);

class TextureSet {
 public:
  TextureSet() = default;
  std::size_t size() const { return resolution_of_.size(); }
  int resolution() const { return resolution_; }
  // The intermediate level's resolution (4 for 16 x 16), or 0 when this resolution has none.
  int reduced_resolution() const { return reduced_resolution_; }
  // The compact level's resolution (8 for 16 x 16), or 0 when this resolution has none.
  int compact_resolution() const { return compact_resolution_; }
  static int compact_resolution_for(int resolution) { return resolution % 2 == 0 && resolution >= 8 ? resolution / 2 : 0; }
  bool empty() const { return resolution_of_.empty(); }
  // Ambient factor in [0, 1] of particle `index` at (u, v). Any thread; no allocation.
  float lookup(std::size_t index, float u, float v) const;
  // Baked direct light: whether the set has it, and its value at (u, v), in [0, 1] times
  // light_max() (the largest baked value). Any thread; no allocation. Only when has_light().
  bool has_light() const { return has_light_; }
  float light_max() const { return light_max_; }
  float lookup_light(std::size_t index, float u, float v) const;
  // 1, reduced_resolution(), compact_resolution() or resolution() (a codeword's).
  int resolution_of(std::size_t index) const { return resolution_of_[index] != 0 ? resolution_of_[index] : resolution_; }
  // Whether particle `index` is stored as a codeword of the set's codebook (kCodebook storage),
  // and which (only when it is).
  bool is_codeword(std::size_t index) const { return resolution_of_[index] == 0; }
  std::uint16_t codeword_of(std::size_t index) const { return relative_[index]; }
  // Every particle's entry of the resolution table, in order: resolution_of(), or 0 for a codeword.
  std::span<const std::uint8_t> resolution_table() const { return resolution_of_; }
  // Particle `index`'s resolution_of()^2 texels (texel (i, j) at j * r + i).
  const std::uint8_t* texels(std::size_t index) const {
    return resolution_of_[index] != 0 ? block_base_[index >> block_shift_] + relative_[index]
                                      : codebook_.data() + std::size_t{relative_[index]} * static_cast<std::size_t>(resolution_ * resolution_);
  }
  // The codebook's texels (resolution()^2 bytes a codeword), empty but with kCodebook storage.
  std::span<const std::uint8_t> codebook() const { return codebook_; }
  // The light plane (resolution()^2 bytes a particle), empty unless has_light().
  std::span<const std::uint8_t> light_texels() const { return light_texels_; }

  // A set from its flat form, as a cache of the render-ready set stores it (textures/TextureCache.h):
  // the resolution table (0 for a codeword), every other particle's texels back to back in particle
  // order (`texels`, `texel_bytes` of them, kept as the set's one slab: no copy), the light plane
  // (empty, or resolution^2 bytes a particle, quantised by `light_max`), the codebook
  // (resolution^2 bytes a codeword) and each codeword particle's codeword, in order. Throws
  // InputError naming `what` when they do not fit together (a level the resolution has no room
  // for, a texel or codeword count that disagrees with the table, a codeword beyond the codebook).
  static TextureSet from_flat(const std::string& what, int resolution, std::vector<std::uint8_t> resolution_of,
                              std::unique_ptr<std::uint8_t[]> texels, std::size_t texel_bytes, float light_max,
                              std::vector<std::uint8_t> light_texels, std::vector<std::uint8_t> codebook = {},
                              std::span<const std::uint16_t> codewords = {});

  // How many particles are stored at each level.
  struct LevelCounts {
    std::size_t one = 0, reduced = 0, compact = 0, full = 0, codeword = 0;
  };
  const LevelCounts& level_counts() const { return counts_; }
  // Texels, codebook, resolution table and offsets, and the light plane when there is one.
  std::size_t memory_bytes() const { return slab_bytes_ + codebook_.size() + light_texels_.size() + tables_bytes(); }
  // What memory_bytes() would be with every particle at full resolution (the same tables), so
  // full_resolution_bytes() - memory_bytes() is what adaptive resolution saves.
  std::size_t full_resolution_bytes() const {
    return resolution_of_.size() * static_cast<std::size_t>(resolution_) * static_cast<std::size_t>(resolution_) + light_texels_.size() +
           tables_bytes();
  }

  // Builds a set from linear AO rows (res * res floats each, the file's layout) streamed in order.
  class Builder {
   public:
    // `tolerance`, in 8-bit steps (max abs over the full-resolution texel centres), chooses each
    // particle's level: < 0 keeps every particle at full resolution; 0 keeps only exactly
    // constant textures as one value (every lookup is then identical to full resolution); T > 0
    // stores a particle as one value (the midrange of its texels) when that is within T of every
    // texel, else at the reduced level when its bilinear lookup at every full-resolution texel
    // centre is within T, else at full resolution. The reduced level is the better, in max error,
    // of the box filter (mean of the covered texels) and the least-squares fit of the bilinear
    // lookup to the texels (both rounded to 8 bits).
    // ao_max is rounded to half precision like the texels (a version 2 file's ao_max already is).
    // With kCompact storage, what would be kept at full resolution is kept at the compact level
    // (the 2 x 2 box filter of its 8-bit texels, rounded), where the resolution has one. With
    // kCodebook storage it is kept as a codeword where it fits one (TextureCodebook.h), else at the
    // reduced level (its 4 x 4 box filter) where that fits the compact level, else at the compact
    // level; finish() builds the codebook, after every row (set_bake_samples first).
    Builder(int resolution, std::size_t count, float gamma, float ao_max, int tolerance = 0,
            TextureStorage storage = TextureStorage::kFull);
    ~Builder();
    Builder(Builder&&) noexcept;
    // The set will have a light plane, quantised by `light_max` (the file's light_max): the
    // brightest light texel becomes 255. Call before the first add_rows; every add_rows must then
    // pass light rows.
    void enable_light(float light_max);
    // The rays per texel of the bake (the noise kCodebook storage fits codewords within; default
    // 49, `vicinity bake`'s default).
    void set_bake_samples(int samples) { samples_ = samples; }
    void add_rows(std::span<const float> ao);  // whole rows
    void add_rows(std::span<const float> ao, std::span<const float> light);  // whole rows, light laid out like ao
    // The same from half-precision bit patterns (IEEE binary16, a version 2 file's rows): the sign
    // bit of `ao` is ignored (the file's inside flag); `light` is empty unless enable_light().
    void add_half_rows(std::span<const std::uint16_t> ao, std::span<const std::uint16_t> light = {});
    TextureSet finish() &&;  // CHECKs that `count` rows were added

   private:
    struct Reducer;
    struct Staging;
    std::uint8_t* start_particle(TextureSet& set);
    void push(TextureSet& set, const std::uint8_t* texels, int res);
    void push_codeword(TextureSet& set, std::uint16_t word);
    TextureSet with_codebook(TextureSet& full);
    void stage_and_push(std::size_t rows, const std::uint16_t* ao_bits, const std::uint16_t* light_bits);
    int resolution_;
    std::size_t count_;
    int tolerance_;
    int compact_ = 0;  // the compact level's resolution when storing compactly, else 0
    bool use_codebook_ = false;  // kCodebook storage
    int samples_ = 49;
    float gamma_ = 2.f, quantised_ao_max_ = 0.f;  // as the table quantises: for the noise model
    std::size_t texels_per_row_;
    std::vector<std::uint8_t> ao_table_, light_table_;  // 2^16 entries each: half bits -> 8 bits
    std::unique_ptr<Staging> staging_;
    std::unique_ptr<Reducer> reducer_;  // the prototype each thread copies; null without a reduced level
    std::unique_ptr<TextureSet> building_;
  };

 private:
  std::size_t tables_bytes() const {
    return resolution_of_.size() + relative_.size() * sizeof(std::uint16_t) + block_base_.size() * sizeof(const std::uint8_t*);
  }
  int resolution_ = 0, reduced_resolution_ = 0, compact_resolution_ = 0;
  int block_shift_ = 8;
  LevelCounts counts_;
  std::vector<std::unique_ptr<std::uint8_t[]>> slabs_;  // the texels; never reallocated
  std::size_t slab_size_ = 0, slab_used_ = 0;         // of the last slab
  std::size_t slab_bytes_ = 0;                        // all slabs together
  std::size_t last_slab_first_block_ = 0;             // the first block in the last slab
  std::vector<std::uint8_t> resolution_of_;  // per particle: 1, reduced_resolution_, compact_resolution_ or resolution_
  std::vector<std::uint16_t> relative_;      // per particle: first texel - its block's base
  std::vector<const std::uint8_t*> block_base_;  // per block of 2^block_shift_ particles: first texel
  bool has_light_ = false;
  float light_max_ = 0.f;
  std::vector<std::uint8_t> light_texels_;   // full resolution, particle k at k * resolution_^2
  std::vector<std::uint8_t> codebook_;       // kCodebook storage: resolution_^2 bytes a codeword
};

}  // namespace vicinity
