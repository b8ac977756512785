// SceneBuilder: the one path by which particles enter a Scene, shared by every loader and
// generator. It validates each record (finite position, finite positive radius), drops or rejects
// invalid ones, enforces --max-particles, keeps positions as float32 relative to a provisional
// origin while streaming and re-bases them on the bounds' centre in finish().
//
// Memory: columns grow in blocks (ChunkedColumn), so a load peaks at the scene's size plus one
// column, whatever the particle count.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "base/InputError.h"
#include "math/Bounds3.h"
#include "scene/ChunkedColumn.h"
#include "scene/LoadOptions.h"
#include "scene/Scene.h"

namespace vicinity {

// Where a record came from, cheap to pass per particle; turned into an InputLocation on error.
struct RecordRef {
  std::uint64_t value = 0;   // 1-based line for text formats, byte offset for binary ones
  bool is_byte_offset = false;
  static RecordRef line(std::uint64_t n) { return {n, false}; }
  static RecordRef byte(std::uint64_t offset) { return {offset, true}; }
};

struct ColumnLayout {
  std::string position_fields[3] = {"x", "y", "z"};  // names used in error messages
  bool has_radius = false;                           // the file gives a radius per record
  std::string radius_field = "radius";
  std::vector<std::string> attribute_names;
  std::vector<bool> categorical;  // per attribute (empty: none): values come from label()
};

// The labels of one categorical attribute in order of first appearance, each interned once.
class LabelTable {
 public:
  // The label's index as an attribute value; throws InputError (at `where`) past kMaxLabels.
  float index(std::string_view label, const InputLocation& where);
  std::vector<std::string> take() { return std::move(labels_); }
  static constexpr std::size_t kMaxLabels = 1u << 16;

 private:
  std::vector<std::string> labels_;
  std::unordered_map<std::string, std::uint32_t> index_;
  std::string last_;  // consecutive records usually repeat a label (one residue's atoms)
  float last_index_ = -1.f;
};

class SceneBuilder {
 public:
  SceneBuilder(std::string source, std::string format, const LoadOptions& options, ColumnLayout layout);

  // Adds one record; `attributes` holds layout.attribute_names.size() values. Returns false when
  // the record was invalid and dropped (--drop-invalid); throws InputError when it is rejected.
  bool add(const double position[3], double radius, const float* attributes, RecordRef where);
  // The same with the file's own id for the particle (LAMMPS atom ids) instead of its index.
  bool add(const double position[3], double radius, const float* attributes, RecordRef where, std::uint32_t id);

  // For formats that declare their count up front: fails early beyond --max-particles, and
  // otherwise reserves the final arrays (at most `max_plausible`, a bound the caller derives from
  // the file's size, so a lying header cannot reserve more than the file could hold).
  void declare_count(std::uint64_t count, std::uint64_t max_plausible, RecordRef where);

  // The value of a categorical attribute for `label` (ColumnLayout::categorical), interning it.
  float label(std::size_t attribute, std::string_view label, RecordRef where) {
    return labels_[attribute].index(label, location(where, layout_.attribute_names[attribute]));
  }

  std::uint64_t records_seen() const { return records_seen_; }
  std::size_t size() const { return x_.size(); }
  void add_note(std::string note) { notes_.push_back(std::move(note)); }
  void set_box(const SimulationBox& box) { box_ = box; }
  InputLocation location(RecordRef where, std::string field = {}) const;

  // Throws InputError when no particle was kept.
  Scene finish() &&;
  // finish() as if the file had no radii: for loaders that learn only at the end that some
  // guessed radii are missing (one radius is then estimated for all, rather than mixing).
  Scene finish_estimating_radius() &&;

 private:
  [[noreturn]] void reject(RecordRef where, const std::string& field, const std::string& why) const;

  std::string source_, format_;
  LoadOptions options_;
  ColumnLayout layout_;

  Vec3d provisional_origin_;
  Bounds3d centre_bounds_, sphere_bounds_;
  ChunkedColumn<float> x_, y_, z_;
  // Radii are stored only once they differ: until then one value stands for all (most files
  // repeat one radius, and a column of it would cost a quarter of the load's memory).
  ChunkedColumn<float> radii_;
  float first_radius_ = 0.f;
  bool radii_vary_ = false;
  std::vector<ChunkedColumn<float>> attributes_;
  std::vector<LabelTable> labels_;  // one per attribute; used only by categorical ones
  ChunkedColumn<std::uint32_t> ids_;
  bool ids_needed_ = false;
  std::uint64_t records_seen_ = 0, dropped_ = 0;
  std::vector<std::string> notes_;
  std::optional<SimulationBox> box_;
};

}  // namespace vicinity
