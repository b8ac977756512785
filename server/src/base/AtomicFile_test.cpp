#include "base/AtomicFile.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "base/InputError.h"

namespace vicinity {
namespace {

// A directory of its own per test, removed afterwards.
class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("vicinity-atomic-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

size_t files_in(const std::filesystem::path& dir) {
  return static_cast<size_t>(std::distance(std::filesystem::directory_iterator(dir), {}));
}

TEST_F(AtomicFileTest, CommitReplacesOldContentWhole) {
  const auto& dir = dir_;
  const auto target = dir / "out.txt";
  { std::ofstream(target) << "old"; }
  {
    AtomicFile file(target);
    file.write("new ");
    EXPECT_EQ(read_all(target), "old");  // not visible before commit
    file.write("content");
    file.commit();
  }
  EXPECT_EQ(read_all(target), "new content");
  EXPECT_EQ(files_in(dir), 1u);  // no temporary left behind
}

TEST_F(AtomicFileTest, AbandonedWriteLeavesNoTraceAndKeepsOldFile) {
  const auto& dir = dir_;
  const auto target = dir / "out.txt";
  { std::ofstream(target) << "old"; }
  {
    AtomicFile file(target);
    file.write("partial");
  }
  EXPECT_EQ(read_all(target), "old");
  EXPECT_EQ(files_in(dir), 1u);
}

TEST(AtomicFile, UnwritableDirectoryIsAnInputErrorNamingThePath) {
  try {
    AtomicFile file("/nonexistent-dir-vicinity/out.ply");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir-vicinity/out.ply"), std::string::npos);
  }
}

}  // namespace
}  // namespace vicinity
