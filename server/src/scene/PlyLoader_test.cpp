#include <gtest/gtest.h>

#include <bit>
#include <cstring>

#include "scene/Loader.h"
#include "scene/TestFiles.h"

namespace vicinity {
namespace {

using testing::expect_input_error;
using testing::write_temp_file;

const std::string kData = VICINITY_TESTDATA_DIR;

// Builds binary PLY bodies byte by byte, independent of the project's own writer.
struct Bytes {
  bool big_endian = false;
  std::string data;
  template <typename T>
  Bytes& put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
    data.append(b, sizeof(T));
    return *this;
  }
};

std::string header(const std::string& encoding, const std::string& body) {
  return "ply\nformat " + encoding + " 1.0\n" + body + "end_header\n";
}

// Two vertices: x y z as float, radius as double, temperature as short, flag as uchar.
std::string two_vertices(bool big_endian) {
  Bytes b{big_endian, {}};
  b.put(1.5f).put(-2.0f).put(0.125f).put(0.5).put(std::int16_t{-300}).put(std::uint8_t{200});
  b.put(3.0f).put(4.0f).put(5.0f).put(0.75).put(std::int16_t{12}).put(std::uint8_t{1});
  return header(big_endian ? "binary_big_endian" : "binary_little_endian",
                "element vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty double radius\n"
                "property short temperature\nproperty uchar flag\n") +
         b.data;
}

void expect_two_vertices(const Scene& s) {
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.position(0), Vec3d(1.5, -2.0, 0.125));
  EXPECT_EQ(s.position(1), Vec3d(3.0, 4.0, 5.0));
  EXPECT_FLOAT_EQ(s.radius(0), 0.5f);
  EXPECT_FLOAT_EQ(s.radius(1), 0.75f);
  ASSERT_EQ(s.attributes().size(), 2u);
  EXPECT_FLOAT_EQ(s.find_attribute("temperature")->values[0], -300.f);
  EXPECT_FLOAT_EQ(s.find_attribute("flag")->values[0], 200.f);
  EXPECT_FLOAT_EQ(s.find_attribute("flag")->values[1], 1.f);
}

TEST(PlyLoader, BinaryLittleEndian) {
  const Scene s = load_scene(write_temp_file("le.ply", two_vertices(false)));
  EXPECT_EQ(s.format(), "ply binary_little_endian");
  expect_two_vertices(s);
}

TEST(PlyLoader, BinaryBigEndian) {
  const Scene s = load_scene(write_temp_file("be.ply", two_vertices(true)));
  EXPECT_EQ(s.format(), "ply binary_big_endian");
  expect_two_vertices(s);
}

TEST(PlyLoader, AsciiSkipsFacesAndListProperties) {
  const Scene s = load_scene(kData + "/ply_ascii_with_faces.ply");
  ASSERT_EQ(s.size(), 3u);
  EXPECT_NEAR(s.position(1).x, -1.5, 1e-7);
  EXPECT_NEAR(s.position(1).z, 1e-3, 1e-6);  // float32 relative to the origin at z = 3
  EXPECT_FLOAT_EQ(s.radius(2), 1.25f);
  ASSERT_EQ(s.attributes().size(), 1u);  // the list property is not an attribute
  EXPECT_FLOAT_EQ(s.find_attribute("material")->values[2], 9.f);
}

TEST(PlyLoader, BinarySkipsElementsBeforeVerticesIncludingLists) {
  Bytes b;
  b.put(std::uint8_t{3}).put(0).put(1).put(2);                // face 0: 3 indices
  b.put(std::uint8_t{1}).put(7);                              // face 1: 1 index
  b.put(1.0f).put(2.0f).put(3.0f);                            // vertex 0
  b.put(4.0f).put(5.0f).put(6.0f);                            // vertex 1
  b.put(9.0f);                                                // an element after the vertices: never read
  const std::string file = header("binary_little_endian",
                                  "element face 2\nproperty list uchar int vertex_indices\n"
                                  "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
                                  "element extra 1\nproperty float w\n") + b.data;
  LoadOptions options;
  options.radius = 0.5;
  const Scene s = load_scene(write_temp_file("faces.ply", file), options);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.position(1), Vec3d(4, 5, 6));
  EXPECT_FLOAT_EQ(s.radius(0), 0.5f);
}

TEST(PlyLoader, DoublePositionsFarFromOrigin) {
  Bytes b;
  b.put(1e6 + 0.001).put(2e6).put(-3e6).put(1e6 + 0.003).put(2e6).put(-3e6);
  const std::string file =
      header("binary_little_endian", "element vertex 2\nproperty double x\nproperty double y\nproperty double z\n") + b.data;
  const Scene s = load_scene(write_temp_file("far.ply", file), [] { LoadOptions o; o.radius = 0.0005; return o; }());
  EXPECT_NEAR(s.position(1).x - s.position(0).x, 0.002, 1e-9);
  EXPECT_NEAR(s.local_position(0).x, -0.001f, 1e-9);
}

TEST(PlyLoader, DeclaredCountBeyondFileIsAnErrorBeforeReading) {
  Bytes b;
  b.put(1.0f).put(2.0f).put(3.0f);
  const std::string h = header("binary_little_endian", "element vertex 1000\nproperty float x\nproperty float y\nproperty float z\n");
  expect_input_error([&] { load_scene(write_temp_file("short.ply", h + b.data)); },
                     {"short.ply: byte " + std::to_string(h.size()), "declares 1000 vertices of 12 bytes but only 12 bytes follow"});
  expect_input_error(
      [] { load_scene(write_temp_file("short-ascii.ply",
                                      header("ascii", "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n") +
                                          "1 2 3\n4 5 6\n")); },
      {"short-ascii.ply:10", "file ends after 2 of the 3 vertices"});
}

TEST(PlyLoader, BadHeadersNameTheLine) {
  expect_input_error([] { load_scene(write_temp_file("nomagic.ply", "plx\nformat ascii 1.0\nend_header\n")); }, {"not a PLY file"});
  expect_input_error([] { load_scene(write_temp_file("noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n")); },
                     {"noend.ply:3", "no 'end_header'"});
  expect_input_error([] { load_scene(write_temp_file("enc.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n")); },
                     {"enc.ply:2", "field 'format'", "unknown encoding 'binary_middle_endian'"});
  expect_input_error([] { load_scene(write_temp_file("type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n")); },
                     {"type.ply:4", "field 'property'", "unknown type 'float128'"});
  expect_input_error([] { load_scene(write_temp_file("orphan.ply", "ply\nformat ascii 1.0\nproperty float x\nend_header\n")); },
                     {"orphan.ply:3", "property before any element"});
  expect_input_error([] { load_scene(write_temp_file("count.ply", "ply\nformat ascii 1.0\nelement vertex -4\nend_header\n")); },
                     {"count.ply:3", "field 'element'"});
  expect_input_error([] { load_scene(write_temp_file("novert.ply", "ply\nformat ascii 1.0\nelement face 0\nend_header\n")); },
                     {"novert.ply", "no 'vertex' element"});
  expect_input_error(
      [] { load_scene(write_temp_file("noy.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float z\nend_header\n1 2\n")); },
      {"noy.ply:3", "field 'y'", "no scalar property 'y'"});
  expect_input_error([] { load_scene(write_temp_file("nofmt.ply", "ply\nelement vertex 0\nend_header\n")); }, {"no 'format' line"});
}

TEST(PlyLoader, BadAsciiValuesNameLineAndProperty) {
  const std::string h = header("ascii", "element vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty float radius\n");
  expect_input_error([&] { load_scene(write_temp_file("word.ply", h + "1 2 3 1\n1 two 3 1\n")); },
                     {"word.ply:10", "field 'y'", "not a number: 'two'"});
  expect_input_error([&] { load_scene(write_temp_file("extra.ply", h + "1 2 3 1 5\n")); }, {"extra.ply:9", "expected 4 values, found 5"});
  expect_input_error([&] { load_scene(write_temp_file("neg.ply", h + "1 2 3 -1\n1 2 3 1\n")); },
                     {"neg.ply:9", "field 'radius'", "must be positive"});
  expect_input_error([&] { load_scene(write_temp_file("inf.ply", h + "1 2 inf 1\n1 2 3 1\n")); }, {"inf.ply:9", "field 'z'"});
}

TEST(PlyLoader, BinaryNanPositionNamesByteOffset) {
  Bytes b;
  b.put(1.0f).put(2.0f).put(3.0f).put(std::numeric_limits<float>::quiet_NaN()).put(5.0f).put(6.0f);
  const std::string h = header("binary_little_endian", "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n");
  const std::string path = write_temp_file("nan.ply", h + b.data);
  expect_input_error([&] { load_scene(path, [] { LoadOptions o; o.radius = 1; return o; }()); },
                     {"nan.ply: byte " + std::to_string(h.size() + 12), "field 'x'", "position is nan"});
  LoadOptions drop;
  drop.radius = 1;
  drop.drop_invalid = true;
  EXPECT_EQ(load_scene(path, drop).size(), 1u);
  LoadOptions few;
  few.max_particles = 1;
  expect_input_error([&] { load_scene(path, few); }, {"nan.ply:3", "declares 2 particles, more than --max-particles 1"});
}

}  // namespace
}  // namespace vicinity
