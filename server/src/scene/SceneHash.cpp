#include "scene/SceneHash.h"

#include <cstdio>
#include <cstring>
#include <span>

namespace vicinity {

namespace {

// A 64-bit multiply-xorshift stream hash over 8-byte words (the mixing of splitmix64 /
// wyhash): fast enough to hash 16 bytes per particle of a 1e9-particle scene in seconds.
class Hasher {
 public:
  void add_word(std::uint64_t w) {
    state_ ^= w + 0x9e3779b97f4a7c15ull + (state_ << 6) + (state_ >> 2);
    state_ = mix(state_);
  }
  void add_bytes(const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    std::size_t i = 0;
    for (; i + 8 <= bytes; i += 8) {
      std::uint64_t w;
      std::memcpy(&w, p + i, 8);
      add_word(w);
    }
    std::uint64_t tail = 0;
    std::memcpy(&tail, p + i, bytes - i);
    add_word(tail ^ (static_cast<std::uint64_t>(bytes) << 56));
  }
  template <typename T>
  void add(std::span<const T> values) { add_bytes(values.data(), values.size_bytes()); }
  std::uint64_t value() const { return mix(state_ ^ 0x2545f4914f6cdd1dull); }

 private:
  static std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  std::uint64_t state_ = 0x6a09e667f3bcc908ull;
};

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

std::uint64_t geometry_hash(const Scene& scene) {
  Hasher h;
  h.add_word(scene.size());
  const Vec3d o = scene.origin();
  h.add_bytes(&o, sizeof o);
  h.add(scene.x());
  h.add(scene.y());
  h.add(scene.z());
  if (scene.has_per_particle_radius()) {
    h.add(scene.radii());
  } else {
    const float r = scene.global_radius();
    h.add_bytes(&r, sizeof r);
  }
  // Traced once, exact duplicates make other BVHs and textures with fewer rows than kept ones:
  // two different geometries for the bakes' content addresses and the textures' check. A
  // scene without duplicates (or keeping them) hashes as before.
  if (!scene.keeps_duplicates()) {
    h.add_word(0x6475706c69636174ull);  // "duplicat"
    h.add_word(scene.duplicates().size());
    h.add(scene.duplicates());
  }
  return h.value();
}

std::string hash_hex(std::uint64_t hash) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
  return buf;
}

std::string describe(const Crop& crop) {
  if (crop.empty()) return "all";
  std::string out;
  if (crop.box)
    out = "box " + number(crop.box->lo.x) + "," + number(crop.box->lo.y) + "," + number(crop.box->lo.z) + ".." +
          number(crop.box->hi.x) + "," + number(crop.box->hi.y) + "," + number(crop.box->hi.z);
  if (crop.attribute && !crop.attribute->labels.empty()) {
    std::string labels;
    for (const std::string& l : crop.attribute->labels) labels += (labels.empty() ? "" : ",") + l;
    out += (out.empty() ? "" : "; ") + std::string("attribute ") + crop.attribute->name + " in {" + labels + "}";
  } else if (crop.attribute) {
    out += (out.empty() ? "" : "; ") + std::string("attribute ") + crop.attribute->name + " in [" +
           number(crop.attribute->lo) + ", " + number(crop.attribute->hi) + "]";
  }
  return out;
}

}  // namespace vicinity
