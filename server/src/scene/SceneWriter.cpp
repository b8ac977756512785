#include "scene/SceneWriter.h"

#include <bit>
#include <charconv>
#include <cstring>
#include <filesystem>

#include "base/AtomicFile.h"
#include "base/InputError.h"

namespace vicinity {

namespace {

// float32 absolute positions are enough unless the origin is far away relative to the extent.
bool needs_double_positions(const Scene& scene) {
  const double extent = std::max(max_component(scene.bounds().extent()), 1e-30);
  const Vec3d o = scene.origin();
  return std::max({std::abs(o.x), std::abs(o.y), std::abs(o.z)}) > 16.0 * extent;
}

std::string safe_name(const std::string& name) {
  std::string out = name;
  for (char& c : out)
    if (c == ' ' || c == '\t' || c == ',' || c == '\n' || c == '\r') c = '_';
  return out.empty() ? "attribute" : out;
}

template <typename T>
void put(std::vector<unsigned char>& out, T value, bool big_endian) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(bytes, bytes + sizeof(T));
  out.insert(out.end(), bytes, bytes + sizeof(T));
}

void append_number(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}
void append_number(std::string& out, float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

}  // namespace

void write_ply(const Scene& scene, const std::string& path, PlyEncoding encoding) {
  const bool doubles = needs_double_positions(scene);
  const char* pos_type = doubles ? "double" : "float";
  static constexpr const char* kEncodings[] = {"ascii", "binary_little_endian", "binary_big_endian"};
  std::string header = "ply\nformat " + std::string(kEncodings[static_cast<int>(encoding)]) + " 1.0\n";
  header += "comment written by vicinity from " + scene.source() + "\n";
  header += "element vertex " + std::to_string(scene.size()) + "\n";
  for (const char* axis : {"x", "y", "z"}) header += std::string("property ") + pos_type + " " + axis + "\n";
  header += "property float radius\n";
  for (const Attribute& a : scene.attributes()) header += "property float " + safe_name(a.name) + "\n";
  header += "end_header\n";

  AtomicFile file(path);
  file.write(header);
  constexpr std::size_t kChunk = 16384;
  if (encoding == PlyEncoding::Ascii) {
    std::string text;
    for (std::size_t i = 0; i < scene.size(); ++i) {
      const Vec3d p = scene.position(i);
      for (int axis = 0; axis < 3; ++axis) {
        if (doubles) append_number(text, p[axis]); else append_number(text, static_cast<float>(p[axis]));
        text += ' ';
      }
      append_number(text, scene.radius(i));
      for (const Attribute& a : scene.attributes()) { text += ' '; append_number(text, a.values[i]); }
      text += '\n';
      if (text.size() > (1u << 20)) { file.write(text); text.clear(); }
    }
    file.write(text);
  } else {
    const bool big = encoding == PlyEncoding::BinaryBigEndian;
    std::vector<unsigned char> bytes;
    for (std::size_t i = 0; i < scene.size(); ++i) {
      const Vec3d p = scene.position(i);
      for (int axis = 0; axis < 3; ++axis) {
        if (doubles) put(bytes, p[axis], big); else put(bytes, static_cast<float>(p[axis]), big);
      }
      put(bytes, scene.radius(i), big);
      for (const Attribute& a : scene.attributes()) put(bytes, a.values[i], big);
      if ((i + 1) % kChunk == 0) { file.write(bytes.data(), bytes.size()); bytes.clear(); }
    }
    file.write(bytes.data(), bytes.size());
  }
  file.commit();
}

void write_csv(const Scene& scene, const std::string& path) {
  const bool doubles = needs_double_positions(scene);
  std::string text = "x,y,z,radius";
  for (const Attribute& a : scene.attributes()) text += "," + safe_name(a.name);
  text += '\n';
  AtomicFile file(path);
  for (std::size_t i = 0; i < scene.size(); ++i) {
    const Vec3d p = scene.position(i);
    for (int axis = 0; axis < 3; ++axis) {
      if (doubles) append_number(text, p[axis]); else append_number(text, static_cast<float>(p[axis]));
      text += ',';
    }
    append_number(text, scene.radius(i));
    for (const Attribute& a : scene.attributes()) { text += ','; append_number(text, a.values[i]); }
    text += '\n';
    if (text.size() > (1u << 20)) { file.write(text); text.clear(); }
  }
  file.write(text);
  file.commit();
}

void write_scene(const Scene& scene, const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".ply") return write_ply(scene, path);
  if (ext == ".csv") return write_csv(scene, path);
  throw InputError(path + ": can only write .ply or .csv");
}

}  // namespace vicinity
