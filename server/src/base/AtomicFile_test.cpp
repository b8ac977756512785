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

TEST_F(AtomicFileTest, SeekingBackOverwritesInPlace) {
  const auto target = dir_ / "table.bin";
  AtomicFile file(target);
  file.write("0000 data");
  EXPECT_EQ(file.position(), 9u);
  file.seek(0);
  file.write("1234");  // a table filled in after the data, as OpenEXR's line offsets are
  EXPECT_EQ(file.position(), 4u);
  file.seek(9);
  file.write("!");
  file.commit();
  EXPECT_EQ(read_all(target), "1234 data!");
}

TEST_F(AtomicFileTest, ScratchFileHasNoNameAndReadsBackWhatWasWritten) {
  FilePtr scratch = open_scratch_beside(dir_ / "out.exr");
  EXPECT_EQ(files_in(dir_), 0u);  // unlinked at once
  ASSERT_GE(std::fputs("spilled rows", scratch.get()), 0);
  std::rewind(scratch.get());
  char back[13] = {};
  ASSERT_EQ(std::fread(back, 1, 12, scratch.get()), 12u);
  EXPECT_STREQ(back, "spilled rows");
  EXPECT_THROW(open_scratch_beside("/nonexistent-dir-vicinity/out.exr"), InputError);
}

}  // namespace
}  // namespace vicinity
