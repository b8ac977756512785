// LiveBake: the vicinity shading of one crop, baked in memory while sessions look at it, in the
// order their views need it. Shared by every session with the same scene, crop and settings
// (live/LiveBakeService.h owns them); the renders of those sessions read its LiveTextures.
//
// Order (rebuilt whenever a view hint is newer than the order):
//   1. an estimate (ParticleBaker::estimate: E x E texels of a few rays) for every particle the
//      last frame hit that has none, most pixels first;
//   2. the texels the last frame read and found not final (its TexelDemand: the four texels of
//      each sample's bilinear lookup), most pixels first (ParticleBaker::bake_texels);
//   3. the rest of those particles' textures, most pixels first (bake_rest, or bake);
//   4. the full texture of every other particle, nearest to the camera first.
// Stand-ins (take_provisional_rows) need no estimate, and in (4) come after every other particle.
// Before the first frame of a crop there is no id buffer: estimates of all particles, nearest
// first, then (3)-(4) by distance. After (2) the view shows what the converged bake shows. A
// particle's texels are exactly those `vicinity bake` writes for the crop, settings and seed
// (its rays depend only on seed, source id and texel), and the float rows go to an unlinked
// spill file as they are baked (partial rows too, so (3) bakes only the texels (2) left), so a
// converged live bake writes the same OpenEXR file as the CLI (write_file()) and builds the
// TextureSet that file would load as.
//
// Threads: step() runs on the service's one bake thread (inside its low-priority arena); hint()
// and the accessors on any thread.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "bake/BakeProgress.h"
#include "bake/BakeScheduler.h"
#include "bake/BakeSettings.h"
#include "live/Reuse.h"
#include "live/ViewCoverage.h"
#include "live/RowSpill.h"
#include "math/Vec3.h"
#include "scene/Crop.h"
#include "textures/LiveTextures.h"
#include "textures/TextureSet.h"
#include "trace/SphereBvh.h"

namespace vicinity {

struct LiveBakeConfig {
  int estimate_resolution = 4;   // texels per side of the first estimate
  int estimate_rays = 9;         // rays per estimate texel (a 3x3 jittered pattern)
  std::size_t estimate_batch = 1024;  // particles per step() while estimating
  std::size_t texels_batch = 256;     // particles per step() while baking the texels views read
  std::size_t full_batch = 512;       // particles per step() while baking full textures (a new hint stops a batch early)
  // A moving view sends a new hint with every frame: the order is rebuilt at most this often,
  // and at most a fifth of the time (a rebuild sorts the crop by distance).
  std::chrono::milliseconds reorder_interval{250};
  std::filesystem::path spill_dir;    // where the float rows are kept (unlinked file); empty: the temp dir
};

class LiveBake {
 public:
  // Throws InputError for settings a live bake cannot use (invalid, or with baked light), and
  // for a spill file that cannot be created.
  LiveBake(std::shared_ptr<const SphereBvh> bvh, Crop crop, BakeSettings settings, LiveBakeConfig config);
  ~LiveBake();
  LiveBake(const LiveBake&) = delete;
  LiveBake& operator=(const LiveBake&) = delete;

  // What the memory bound counts for a crop of `particles` (textures, scheduler grid estimate, order).
  static std::size_t memory_estimate(std::size_t particles, const BakeSettings& settings, const LiveBakeConfig& config);
  std::size_t memory_bytes() const;

  // Any thread: a view's newest hint replaces that view's older one (views are told apart by `view`).
  void hint(std::uint64_t view, ViewHint hint);
  void forget_view(std::uint64_t view);

  // The bake thread: one batch of the current order, stopping between particles once *stop is
  // set or a view's hint changed the order. Returns false when every particle has its full texture.
  bool step(const std::atomic<bool>* stop);
  bool converged() const { return full_.load(std::memory_order_acquire) == bvh_->size(); }

  // Once converged: the file `vicinity bake` writes for this crop and settings (atomically), and
  // the TextureSet loading it would give (at `tolerance` and `storage`, LoadTextures.h's defaults). The file is
  // made of the rows, the BVH, the crop and the settings only: the static form writes it after
  // the bake, and its live textures, are gone.
  void write_file(const std::string& path) const;
  static void write_file(const RowSpill& rows, const SphereBvh& bvh, const Crop& crop, const BakeSettings& settings, const std::string& path);
  TextureSet build_texture_set(int tolerance, TextureStorage storage) const;

  // Takes the rows `pairs` names from another crop's bake (exact_reuse(): the same texels bit for
  // bit) as full textures, before the first step. Returns how many it took.
  std::size_t take_rows(const RowSpill& donor, std::span<const ReusePair> pairs);
  std::uint64_t reused() const { return reused_; }
  // Takes those rows as stand-ins instead (approximate_reuse(): close to, not equal to, this
  // crop's texels), before the first step: shown at once, every texel still baked, and those
  // particles no view shows baked last (after every other particle), so the bake converges to
  // the exact file all the same. Returns how many it took.
  std::size_t take_provisional_rows(const RowSpill& donor, std::span<const ReusePair> pairs);
  std::uint64_t provisional() const { return provisional_count_; }
  const std::shared_ptr<RowSpill>& rows() const { return rows_; }

  const SphereBvh& bvh() const { return *bvh_; }
  const std::shared_ptr<const SphereBvh>& bvh_ptr() const { return bvh_; }
  const Crop& crop() const { return crop_; }
  const BakeSettings& settings() const { return settings_; }
  const LiveTextures& textures() const { return textures_; }
  std::size_t particles() const { return bvh_->size(); }
  std::uint64_t estimated() const { return estimated_.load(std::memory_order_relaxed); }
  std::uint64_t full() const { return full_.load(std::memory_order_relaxed); }
  std::uint64_t rays() const { return progress_.rays.load(std::memory_order_relaxed); }
  // Steps that finished what the views' last frames hit: their estimates, then their full
  // textures (the moments worth a frame at once).
  std::uint64_t milestones() const { return milestones_.load(std::memory_order_relaxed); }

 private:
  enum class Pass : std::uint8_t { estimate, texels, full };
  struct Item {
    std::uint32_t prim;
    Pass pass;
    bool seen;            // in a view's last frame (a step never mixes these with the rest)
    std::uint32_t wanted;  // texels pass: which of wanted_'s masks
  };
  struct Scratch;
  void rebuild_order();
  // The pass's work for one particle, on a bake thread.
  void bake_estimate(ParticleBaker& baker, std::uint32_t prim);
  void bake_wanted(ParticleBaker& baker, const Item& item);
  void bake_full(ParticleBaker& baker, std::uint32_t prim);
  void publish_full(std::uint32_t prim, std::span<const float> ao, std::span<const std::uint8_t> inside, bool hidden);
  bool needs(const Item& item) const;

  std::shared_ptr<const SphereBvh> bvh_;
  Crop crop_;
  BakeSettings settings_;
  LiveBakeConfig config_;
  std::size_t texels_;
  BakeScheduler scheduler_;
  LiveTextures textures_;
  std::unique_ptr<Scratch> scratch_;
  std::shared_ptr<RowSpill> rows_;  // the float rows of every full texture, in primitive order
  BakeProgress progress_;
  std::atomic<std::uint64_t> estimated_{0}, full_{0}, milestones_{0};
  std::atomic<std::uint32_t> ao_max_bits_{0};
  std::uint64_t reused_ = 0;  // the largest full-texture value (what the file's ao_max is)

  std::mutex hints_mutex_;
  std::vector<std::pair<std::uint64_t, ViewHint>> hints_;  // per view, the newest
  std::uint64_t hints_serial_ = 0;
  std::atomic<bool> reorder_{false};  // a hint changed the order and a rebuild is due: the batch stops
  // When the next rebuild for a changed hint is due (steady clock, ns).
  std::atomic<std::int64_t> reorder_due_ns_{0};
  bool reorder_due() const;

  // Bake thread only.
  std::uint64_t order_serial_ = ~0ull;
  std::vector<Item> order_;
  static constexpr std::size_t kRestChunk = 256;  // particles reordered together (rebuild_order)
  std::vector<std::uint32_t> morton_;  // the primitives in Morton order (trace/MortonOrder.h)
  std::vector<std::uint64_t> wanted_;  // texel masks of the texels pass (texel_mask words each)
  std::vector<std::uint32_t> visible_index_;  // per primitive: its mask in wanted_ (scratch of rebuild_order)
  std::size_t cursor_ = 0;
  std::vector<Item> batch_;
  // Per primitive: the hidden-particle probe let a ray escape in an earlier texels pass
  // (bake threads, one per particle at a time).
  std::unique_ptr<std::uint8_t[]> probe_passed_;
  // Per primitive, once take_provisional_rows() took any: whether its texture started as a
  // stand-in (the order puts those last); empty otherwise.
  std::vector<std::uint8_t> provisional_;
  std::uint64_t provisional_count_ = 0;
};

}  // namespace vicinity
