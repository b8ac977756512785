// Tests of LineReader::skip (scene/FileReader.h): it must leave the reader exactly where n calls
// of next() would, across buffer refills, with lines of every length and a last line without a
// terminator.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "scene/FileReader.h"
#include "scene/TestFiles.h"

namespace vicinity {
namespace {

TEST(LineReader, SkipEndsWhereNextWould) {
  // ~3 MiB: three refills of the 1 MiB buffer; lines of 0 to 300 bytes, some of 5000.
  std::mt19937 rng(7);
  std::string text;
  std::size_t lines = 0;
  while (text.size() < (3u << 20)) {
    const std::size_t length = rng() % 50 == 0 ? 5000 : rng() % 300;
    text += std::string(length, static_cast<char>('a' + lines % 26)) + (lines % 7 == 0 ? "\r\n" : "\n");
    ++lines;
  }
  text += "last line without a newline";
  ++lines;
  const std::string path = testing::write_temp_file("lines.txt", text);
  for (const std::uint64_t n : {std::uint64_t{0}, std::uint64_t{1}, std::uint64_t{999}, std::uint64_t{12345},
                                static_cast<std::uint64_t>(lines - 1), static_cast<std::uint64_t>(lines),
                                static_cast<std::uint64_t>(lines + 10)}) {
    LineReader by_next(path), by_skip(path);
    std::string_view line;
    std::uint64_t read = 0;
    while (read < n && by_next.next(line)) ++read;
    EXPECT_EQ(by_skip.skip(n), read) << n;
    EXPECT_EQ(by_skip.line_number(), by_next.line_number()) << n;
    EXPECT_EQ(by_skip.offset_after_line(), by_next.offset_after_line()) << n;
    if (read > 0) {
      EXPECT_EQ(by_skip.line_offset(), by_next.line_offset()) << n;
    }
    std::string_view a, b;
    const bool more = by_next.next(a);
    EXPECT_EQ(by_skip.next(b), more) << n;
    if (more) {
      EXPECT_EQ(a, b) << n;
    }
  }
}

TEST(LineReader, SkipFromAnOffsetNumbersLinesAsInTheFile) {
  const std::string path = testing::write_temp_file("offset.txt", "one\ntwo\nthree\nfour\nfive\n");
  LineReader reader(path, 8);  // "three"
  reader.continue_line_numbers_after(2);
  EXPECT_EQ(reader.skip(2), 2u);
  EXPECT_EQ(reader.line_number(), 4u);
  EXPECT_EQ(reader.line_offset(), 14u);
  std::string_view line;
  ASSERT_TRUE(reader.next(line));
  EXPECT_EQ(line, "five");
  EXPECT_EQ(reader.skip(3), 0u);
}

}  // namespace
}  // namespace vicinity
