#include "scene/SceneBuilder.h"

#include <cmath>
#include <cstdio>

#include "scene/Duplicates.h"
#include "scene/RadiusEstimate.h"

namespace vicinity {

namespace {

// Positions and radii beyond this are rejected: relative coordinates (up to twice this) and
// squared distances must stay finite in float32.
constexpr double kMaxCoordinate = 1e30;

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

float LabelTable::index(std::string_view label, const InputLocation& where) {
  if (last_index_ >= 0.f && label == last_) return last_index_;
  const std::string key(label);
  auto it = index_.find(key);
  if (it == index_.end()) {
    if (labels_.size() >= kMaxLabels)
      throw InputError(where, "more than " + std::to_string(kMaxLabels) + " distinct labels");
    it = index_.emplace(key, static_cast<std::uint32_t>(labels_.size())).first;
    labels_.push_back(key);
  }
  last_ = key;
  last_index_ = static_cast<float>(it->second);
  return last_index_;
}

SceneBuilder::SceneBuilder(std::string source, std::string format, const LoadOptions& options, ColumnLayout layout)
    : source_(std::move(source)), format_(std::move(format)), options_(options), layout_(std::move(layout)),
      attributes_(layout_.attribute_names.size()), labels_(layout_.attribute_names.size()) {
  layout_.categorical.resize(layout_.attribute_names.size(), false);
}

InputLocation SceneBuilder::location(RecordRef where, std::string field) const {
  return where.is_byte_offset ? InputLocation::at_byte(source_, where.value, std::move(field))
                              : InputLocation::at_line(source_, where.value, std::move(field));
}

void SceneBuilder::reject(RecordRef where, const std::string& field, const std::string& why) const {
  throw InputError(location(where, field), why + " (use --drop-invalid to drop such particles)");
}

void SceneBuilder::declare_count(std::uint64_t count, std::uint64_t max_plausible, RecordRef where) {
  if (count > options_.max_particles)
    throw InputError(location(where), "declares " + std::to_string(count) + " particles, more than --max-particles " +
                                          std::to_string(options_.max_particles));
  if (x_.size() != 0) return;
  const std::size_t n = static_cast<std::size_t>(std::min(count, max_plausible));
  x_.reserve(n);
  y_.reserve(n);
  z_.reserve(n);
  for (ChunkedColumn<float>& a : attributes_) a.reserve(n);
}

bool SceneBuilder::add(const double position[3], double radius, const float* attributes, RecordRef where) {
  return add(position, radius, attributes, where, static_cast<std::uint32_t>(records_seen_));
}

bool SceneBuilder::add(const double position[3], double radius, const float* attributes, RecordRef where,
                       std::uint32_t id) {
  ++records_seen_;
  const bool use_file_radius = layout_.has_radius && !options_.radius;
  for (int axis = 0; axis < 3; ++axis) {
    if (!(std::abs(position[axis]) <= kMaxCoordinate)) {
      if (!options_.drop_invalid)
        reject(where, layout_.position_fields[axis],
               std::isfinite(position[axis]) ? "position " + format_number(position[axis]) + " is beyond +-1e30"
                                             : "position is " + format_number(position[axis]));
      ++dropped_;
      return false;
    }
  }
  if (use_file_radius && !(radius > 0.0 && radius <= kMaxCoordinate)) {
    if (!options_.drop_invalid)
      reject(where, layout_.radius_field,
             !std::isfinite(radius) ? "radius is " + format_number(radius)
             : radius > 0.0         ? "radius " + format_number(radius) + " is beyond 1e30"
                                    : "radius must be positive, got " + format_number(radius));
    ++dropped_;
    return false;
  }
  if (x_.size() >= options_.max_particles)
    throw InputError(location(where), "more than --max-particles " + std::to_string(options_.max_particles) +
                                          " particles");

  const Vec3d p{position[0], position[1], position[2]};
  if (x_.size() == 0) provisional_origin_ = options_.origin.value_or(p);
  const Vec3d local = p - provisional_origin_;
  x_.push_back(static_cast<float>(local.x));
  y_.push_back(static_cast<float>(local.y));
  z_.push_back(static_cast<float>(local.z));
  centre_bounds_.extend(p);
  if (use_file_radius) {
    const float r32 = static_cast<float>(radius);
    if (x_.size() == 1) first_radius_ = r32;
    if (!radii_vary_ && r32 != first_radius_) {  // first different radius: materialise the column
      radii_vary_ = true;
      for (std::size_t i = 0; i + 1 < x_.size(); ++i) radii_.push_back(first_radius_);
    }
    if (radii_vary_) radii_.push_back(r32);
    const double r = r32;
    sphere_bounds_.extend(p - Vec3d(r, r, r));
    sphere_bounds_.extend(p + Vec3d(r, r, r));
  }
  for (std::size_t a = 0; a < attributes_.size(); ++a) attributes_[a].push_back(attributes[a]);

  // The first id that is not its index (after a drop, or a file's own ids): until then every id
  // was its index, so backfill those and store ids from here on.
  if (!ids_needed_ && id != x_.size() - 1) {
    ids_needed_ = true;
    for (std::size_t i = 0; i + 1 < x_.size(); ++i) ids_.push_back(static_cast<std::uint32_t>(i));
  }
  if (ids_needed_) ids_.push_back(id);
  return true;
}

Scene SceneBuilder::finish_estimating_radius() && {
  layout_.has_radius = false;
  radii_vary_ = false;
  (void)radii_.take();
  return std::move(*this).finish();
}

Scene SceneBuilder::finish() && {
  if (x_.size() == 0) {
    if (dropped_ > 0)
      throw InputError(source_ + ": all " + std::to_string(dropped_) + " particles are invalid and were dropped");
    throw InputError(source_ + ": no particles");
  }
  SceneData data;
  data.source = source_;
  data.format = format_;
  data.notes = std::move(notes_);
  if (dropped_ > 0)
    data.notes.push_back("dropped " + std::to_string(dropped_) + " invalid particle(s) of " +
                         std::to_string(records_seen_) + " (--drop-invalid)");

  // The origin is the centre of the final bounds. Those depend on the radius, and an estimated
  // radius needs the positions, which is fine in the provisional frame (distances do not change).
  std::vector<float> radii = radii_.take();  // empty unless radii vary
  float global_radius = first_radius_;
  if (options_.radius) {
    global_radius = static_cast<float>(*options_.radius);
    if (layout_.has_radius) data.notes.push_back("radii in the file replaced by --radius");
  }

  Bounds3d bounds = sphere_bounds_;
  data.x = x_.take();
  data.y = y_.take();
  data.z = z_.take();
  if (!options_.radius && !layout_.has_radius) {
    const RadiusEstimate estimate = estimate_radius(data.x, data.y, data.z);
    global_radius = estimate.radius;
    data.notes.push_back("no radius in the file: estimated " + format_number(estimate.radius) + " as " +
                         estimate.method + " (use --radius to set one)");
  }
  if (radii.empty()) {
    const double r = global_radius;
    bounds = Bounds3d(centre_bounds_.lo - Vec3d(r, r, r), centre_bounds_.hi + Vec3d(r, r, r));
  }

  data.origin = options_.origin.value_or(bounds.centre());
  // Re-base in double: value + (provisional origin - final origin), rounded to float once more.
  const Vec3d shift = provisional_origin_ - data.origin;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<float>& column = axis == 0 ? data.x : (axis == 1 ? data.y : data.z);
    if (shift[axis] != 0.0)
      for (float& v : column) v = static_cast<float>(static_cast<double>(v) + shift[axis]);
  }
  data.radii = std::move(radii);
  data.global_radius = global_radius;
  data.bounds = bounds;
  data.attributes.reserve(attributes_.size());
  for (std::size_t a = 0; a < attributes_.size(); ++a)
    data.attributes.push_back({layout_.attribute_names[a], attributes_[a].take(),
                               layout_.categorical[a] ? labels_[a].take() : std::vector<std::string>{}});
  if (ids_needed_) data.source_ids = ids_.take();
  data.box = box_;
  data.duplicates = find_duplicates(data.x, data.y, data.z, data.radii);
  data.keep_duplicates = options_.keep_duplicates;
  if (!data.duplicates.empty())
    data.notes.push_back(std::to_string(data.duplicates.size()) + " particle(s) repeat an earlier one's centre and radius: " +
                         (options_.keep_duplicates ? "traced like the others (--keep-duplicates)"
                                                   : "traced and baked once, shown with the first of each group's attributes"));
  return Scene(std::move(data));
}

}  // namespace vicinity
