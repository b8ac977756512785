// Scene: the particles of one data set, immutable after load.
//
// Structure of arrays: x, y, z as float32 *relative to a double-precision origin* (the centre of
// the bounds), so a data set at 1e6 + 0.001 keeps the relative precision of one near zero; a
// radius per particle or one global radius; any number of named float32 attributes. Particle ids
// are the index of the record in the source file, or the file's own atom ids where it has them
// (LAMMPS data files); they are stored only when they differ from the index.
// Crops and other subsets are index lists over a Scene, never copies of its data. Exact
// duplicates (the same centre and radius as an earlier particle) are listed, and crops leave them
// out unless the user keeps them (scene/Duplicates.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "math/Bounds3.h"
#include "math/Vec3.h"

namespace vicinity {

// A named per-particle value. A categorical attribute (element, residue name, chain) has
// labels: its values are small integers, indices into `labels` (exact in float32), so colour
// maps, statistics and range crops work on it unchanged and label crops map names to indices.
struct Attribute {
  std::string name;
  std::vector<float> values;
  std::vector<std::string> labels{};  // empty: numeric
  bool categorical() const { return !labels.empty(); }
  // The index of `label`, or -1.
  int label_index(std::string_view label) const;
};

// The periodic cell a file declares (LAMMPS box, .gro box line, PDB CRYST1): the corner `origin`
// and the edge vectors a, b, c, absolute. Informational: rendering never clips to it.
struct SimulationBox {
  Vec3d origin;
  Vec3d a, b, c;
};

// The plain data a Scene is made of. Filled by SceneBuilder (loaders, generators).
struct SceneData {
  std::string source;                   // file name or generator description
  std::string format;                   // e.g. "ply (binary_little_endian)"
  Vec3d origin;                         // absolute position that x/y/z are relative to
  std::vector<float> x, y, z;           // positions relative to origin
  std::vector<float> radii;             // empty: every particle has global_radius
  float global_radius = 0.f;
  std::vector<Attribute> attributes;    // each with one value per particle
  std::vector<std::uint32_t> source_ids;  // empty: id == index
  Bounds3d bounds;                      // of the spheres (centre +- radius), absolute
  std::optional<SimulationBox> box;     // the file's periodic cell, if it declares one
  std::vector<std::string> notes;       // what loading decided: estimates, dropped records, ...
  // Particles whose centre and radius repeat an earlier one's bit for bit (scene/Duplicates.h),
  // ascending; select() leaves them out of every crop unless keep_duplicates.
  std::vector<std::uint32_t> duplicates;
  bool keep_duplicates = false;         // --keep-duplicates: trace and bake them like the others
};

class Scene {
 public:
  explicit Scene(SceneData data);  // CHECKs that the arrays agree in size
  Scene(Scene&&) = default;
  Scene& operator=(Scene&&) = default;
  Scene(const Scene&) = delete;  // scenes are large: share them, do not copy them
  Scene& operator=(const Scene&) = delete;

  std::size_t size() const { return data_.x.size(); }
  const std::string& source() const { return data_.source; }
  const std::string& format() const { return data_.format; }
  const std::vector<std::string>& notes() const { return data_.notes; }

  const Vec3d& origin() const { return data_.origin; }
  std::span<const float> x() const { return data_.x; }
  std::span<const float> y() const { return data_.y; }
  std::span<const float> z() const { return data_.z; }
  Vec3f local_position(std::size_t i) const { return {data_.x[i], data_.y[i], data_.z[i]}; }
  Vec3d position(std::size_t i) const { return data_.origin + Vec3d(local_position(i)); }

  bool has_per_particle_radius() const { return !data_.radii.empty(); }
  float radius(std::size_t i) const { return data_.radii.empty() ? data_.global_radius : data_.radii[i]; }
  std::span<const float> radii() const { return data_.radii; }  // empty if global
  float global_radius() const { return data_.global_radius; }

  const std::vector<Attribute>& attributes() const { return data_.attributes; }
  const Attribute* find_attribute(std::string_view name) const;

  std::uint32_t source_id(std::size_t i) const {
    return data_.source_ids.empty() ? static_cast<std::uint32_t>(i) : data_.source_ids[i];
  }
  const Bounds3d& bounds() const { return data_.bounds; }
  // Exact duplicates (scene/Duplicates.h): ascending indices, and whether crops keep them.
  std::span<const std::uint32_t> duplicates() const { return data_.duplicates; }
  bool keeps_duplicates() const { return data_.keep_duplicates || data_.duplicates.empty(); }
  const std::optional<SimulationBox>& box() const { return data_.box; }
  Bounds3f local_bounds() const;  // bounds relative to origin

  // Bytes held by the particle arrays (what a user pays in memory for this scene).
  std::size_t memory_bytes() const;

 private:
  SceneData data_;
};

}  // namespace vicinity
