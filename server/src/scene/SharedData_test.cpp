// The team's real data in ../shared/data (not in a user's clone: these tests skip without it).
#include <gtest/gtest.h>

#include <filesystem>

#include "base/InputError.h"
#include "scene/Loader.h"

namespace vicinity {
namespace {

const std::string kShared = VICINITY_SHARED_DATA_DIR;

std::string shared_file(const std::string& name) {
  const std::string path = kShared + "/" + name;
  return std::filesystem::exists(path) ? path : std::string();
}

TEST(SharedData, MpmSamplePlyAndCsvAgree) {
  const std::string ply = shared_file("mpm3d_sample_t1_0.60s.ply"), csv = shared_file("mpm3d_sample_t1_0.60s.csv");
  if (ply.empty() || csv.empty()) GTEST_SKIP() << "../shared/data not present";
  const Scene a = load_scene(ply), b = load_scene(csv);
  ASSERT_EQ(a.size(), 20000u);
  ASSERT_EQ(b.size(), 20000u);
  EXPECT_NEAR(a.radius(0), 0.00390625, 1e-9);
  for (const char* name : {"vel_mag", "J", "Jp", "material"}) {
    ASSERT_NE(a.find_attribute(name), nullptr) << name;
    ASSERT_NE(b.find_attribute(name), nullptr) << name;
  }
  const auto& material = a.find_attribute("material")->values;
  EXPECT_EQ(*std::max_element(material.begin(), material.end()), 2.f);
  for (std::size_t i = 0; i < a.size(); i += 97) {
    EXPECT_LT(length(a.position(i) - b.position(i)), 1e-6) << i;
    const Vec3d p = a.position(i);
    EXPECT_TRUE(p.x >= 0 && p.x <= 1 && p.y >= 0 && p.y <= 1 && p.z >= 0 && p.z <= 1) << i;
  }
}

TEST(SharedData, SpceWaterDumpTakesWrappedCoordinatesAndTimesteps) {
  const std::string dump = shared_file("spce_all_coords.lammpstrj");
  if (dump.empty()) GTEST_SKIP() << "../shared/data not present";
  const Scene first = load_scene(dump);
  ASSERT_EQ(first.size(), 4500u);
  EXPECT_EQ(first.find_attribute("xs"), nullptr);  // alternative coordinates are not attributes
  EXPECT_NE(first.find_attribute("type"), nullptr);
  try {
    LoadOptions o;
    o.timestep = -12345;
    load_scene(dump, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the file has timesteps"), std::string::npos);
  }
}

}  // namespace
}  // namespace vicinity
