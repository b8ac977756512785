// TextureFile tests: bit-exact round trips through the streaming writer, the file as OpenEXR's own
// reader sees it, chunked reading, atomic commit and cleanup, header matching, and every kind of
// bad file a user can hand the readers.
#include "textures/TextureFile.h"

#include <gtest/gtest.h>

#include <ImathBox.h>
#include <half.h>
#include <ImfChannelList.h>
#include <ImfCompression.h>
#include <ImfFloatAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfIntAttribute.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <ImfVecAttribute.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "base/InputError.h"
#include "base/TestFiles.h"
#include "math/Rng.h"

namespace vicinity {
namespace {

namespace fs = std::filesystem;

// A directory of its own per test, removed afterwards.
struct TempDir : testing::TempDir {
  TempDir() : testing::TempDir("vicinity-texfile") {}
};

using testing::read_all;
using testing::write_all;

// Runs f, expects an InputError and that its message contains every one of `parts`.
void expect_input_error(const std::function<void()>& f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    const std::string message = e.what();
    for (const std::string& part : parts)
      EXPECT_NE(message.find(part), std::string::npos) << "message: " << message << "\nmissing: " << part;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
  }
}

TextureFileInfo make_info(int resolution, std::uint64_t particles) {
  TextureFileInfo info;
  info.particles = particles;
  info.resolution = resolution;
  info.samples = 64;
  info.seed = 18446744073709551557ull;  // above INT64_MAX: must survive as a decimal string
  info.gamma = 2.2f;
  info.background = "sky up=0,0,1 top=1 bottom=0.2";
  info.scene_hash = 0x0123456789abcdefull;
  info.crop = "box 0,0,0..1,1,1";
  info.extra = {{"bake.dilate", "2"}, {"bake.threads", "16"}};
  return info;
}

struct Rows {
  std::vector<float> ao;
  std::vector<std::uint8_t> inside;
};

// Deterministic pseudo-random rows: ao in [0, 1.25), about a quarter of the texels inside. The
// values are half-precision ones, which a version 2 file gives back bit for bit.
Rows make_rows(int resolution, std::uint64_t particles, std::uint64_t seed) {
  Rng rng(seed);
  Rows rows;
  const std::size_t n = static_cast<std::size_t>(particles) * std::size_t(resolution * resolution);
  rows.ao.resize(n);
  rows.inside.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    rows.ao[k] = stored_texture_value(rng.uniform_float() * 1.25f);
    rows.inside[k] = rng.uniform_float() < 0.25f ? 1 : 0;
  }
  return rows;
}

float finite_max(const std::vector<float>& values) {
  float best = 0.f;
  bool any = false;
  for (float v : values)
    if (std::isfinite(v) && (!any || v > best)) best = v, any = true;
  return best;
}

// Writes `rows` through a TextureFileWriter in chunks of the given row counts.
void write_set(const std::string& path, const TextureFileInfo& info, const Rows& rows,
               std::initializer_list<std::size_t> chunks) {
  TextureFileWriter writer(path, info);
  const std::size_t texels = info.texels_per_row();
  std::size_t row = 0;
  for (std::size_t count : chunks) {
    writer.append(std::span(rows.ao).subspan(row * texels, count * texels),
                  std::span(rows.inside).subspan(row * texels, count * texels));
    row += count;
  }
  writer.commit();
}

void expect_bits_equal(const std::vector<float>& a, const std::vector<float>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k)
    ASSERT_EQ(std::bit_cast<std::uint32_t>(a[k]), std::bit_cast<std::uint32_t>(b[k])) << "texel " << k;
}

void expect_info_equal(const TextureFileInfo& a, const TextureFileInfo& b) {
  EXPECT_EQ(a.particles, b.particles);
  EXPECT_EQ(a.resolution, b.resolution);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(std::bit_cast<std::uint32_t>(a.gamma), std::bit_cast<std::uint32_t>(b.gamma));
  EXPECT_EQ(a.background, b.background);
  EXPECT_EQ(a.scene_hash, b.scene_hash);
  EXPECT_EQ(a.crop, b.crop);
  EXPECT_EQ(std::bit_cast<std::uint32_t>(a.ao_max), std::bit_cast<std::uint32_t>(b.ao_max));
  EXPECT_EQ(a.extra, b.extra);
}

// A hand-made EXR with the texture file's header (res, particles), `mutate` applied to it, and
// every channel the header then has filled with `ao_fill`/0: for files other tools might write.
void write_variant(const std::string& path, int res, int particles,
                   const std::function<void(Imf::Header&)>& mutate, float ao_fill = 0.25f) {
  Imf::Header header(res * res, particles);
  header.compression() = Imf::ZIP_COMPRESSION;
  header.channels().insert("ao", Imf::Channel(Imf::FLOAT));
  header.channels().insert("inside", Imf::Channel(Imf::FLOAT));
  header.insert("vicinity.format", Imf::StringAttribute("vicinity-textures 1"));
  header.insert("vicinity.particles", Imf::StringAttribute(std::to_string(particles)));
  header.insert("vicinity.resolution", Imf::IntAttribute(res));
  header.insert("vicinity.samples", Imf::IntAttribute(49));
  header.insert("vicinity.seed", Imf::StringAttribute("7"));
  header.insert("vicinity.gamma", Imf::FloatAttribute(2.f));
  header.insert("vicinity.background", Imf::StringAttribute("uniform 1"));
  header.insert("vicinity.scene_hash", Imf::StringAttribute("00000000000000ff"));
  header.insert("vicinity.crop", Imf::StringAttribute("all"));
  header.insert("vicinity.ao_max", Imf::FloatAttribute(ao_fill));
  mutate(header);

  const Imath::Box2i window = header.dataWindow();
  const std::int64_t width = std::int64_t(window.max.x) - window.min.x + 1;
  const std::int64_t height = std::int64_t(window.max.y) - window.min.y + 1;
  const auto pixels = static_cast<std::size_t>(width * height);
  // OutputFile does not convert: each slice has its channel's type (FLOAT or HALF here).
  std::vector<std::vector<float>> floats;
  std::vector<std::vector<half>> halves;
  floats.reserve(8);
  halves.reserve(8);
  Imf::FrameBuffer frame;
  for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
    const float fill = std::string(it.name()) == "ao" ? ao_fill : 0.f;
    const void* data = nullptr;
    std::size_t size = 0;
    if (it.channel().type == Imf::HALF) {
      data = halves.emplace_back(pixels, half(fill)).data();
      size = sizeof(half);
    } else {
      data = floats.emplace_back(pixels, fill).data();
      size = sizeof(float);
    }
    frame.insert(it.name(), Imf::Slice::Make(it.channel().type, data, window, size,
                                             size * static_cast<std::size_t>(width)));
  }
  Imf::OutputFile out(path.c_str(), header);
  out.setFrameBuffer(frame);
  out.writePixels(static_cast<int>(height));
}

// Removes attribute `name` by rebuilding the header: OpenEXR 3.1's Header::erase leaks the attribute.
void remove(Imf::Header& header, const char* name) {
  Imf::Header rebuilt;  // its default attributes are all overwritten below (same types)
  for (auto it = header.begin(); it != header.end(); ++it)
    if (std::string(it.name()) != name) rebuilt.insert(it.name(), it.attribute());
  header = rebuilt;
}

// Sets attribute `name` of `header` to `value`, whatever type it had (insert refuses a change of type).
void set(Imf::Header& header, const char* name, const Imf::Attribute& value) {
  remove(header, name);
  header.insert(name, value);
}

// ---------------------------------------------------------------------------------------------
// Round trips

TEST(TextureFile, RoundTripGivesTheValuesRoundedToHalfAndTheInsideFlagsExactly) {
  TempDir dir;
  const std::string path = dir.file("small.exr");
  TextureFileInfo info = make_info(4, 3);
  info.ao_max = 123.f;  // ignored by the writer
  Rows rows = make_rows(4, 3, 1);
  // Values a quantiser or a sloppy format would bend: -0 (inside and not), the smallest half
  // denormal, a float denormal (below half's range), exact 1, above 1, values half rounds.
  rows.ao[0] = -0.f;
  rows.inside[0] = 0;
  rows.ao[3] = 0.f;
  rows.inside[3] = 1;  // an inside texel of value 0 is stored as -0
  rows.ao[1] = std::ldexp(1.f, -24);
  rows.ao[4] = std::numeric_limits<float>::denorm_min();
  rows.ao[2] = 1.f;
  rows.ao[17] = 1.75f;
  rows.ao[47] = 0.1f;
  rows.ao[46] = 1.f + std::ldexp(1.f, -11);  // halfway between two halves: rounds to even, 1
  write_set(path, info, rows, {3});

  const TextureFileData data = read_texture_file(path);
  TextureFileInfo expected = info;
  expected.ao_max = 1.75f;
  expect_info_equal(data.info, expected);
  EXPECT_EQ(data.info.format_version, 2);
  std::vector<float> rounded(rows.ao.size());
  for (std::size_t k = 0; k < rounded.size(); ++k) rounded[k] = stored_texture_value(rows.ao[k]);
  expect_bits_equal(data.ao, rounded);
  EXPECT_EQ(std::bit_cast<std::uint32_t>(data.ao[0]), 0u);  // +0, not -0: the sign is the inside flag
  EXPECT_EQ(data.ao[1], std::ldexp(1.f, -24));
  EXPECT_EQ(data.ao[4], 0.f);
  EXPECT_EQ(data.ao[46], 1.f);
  EXPECT_NEAR(data.ao[47], 0.1f, 0.1f * std::ldexp(1.f, -11));  // within half a half ulp
  EXPECT_EQ(data.inside, rows.inside);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"small.exr"});
}

TEST(TextureFile, RoundTripOfRowsAppendedInUnevenChunksIsBitExact) {
  TempDir dir;
  const std::string path = dir.file("big.exr");
  const TextureFileInfo info = make_info(16, 1000);
  const Rows rows = make_rows(16, 1000, 2);
  TextureFileWriter writer(path, info);
  const std::size_t texels = 256;
  std::size_t row = 0;
  for (std::size_t count : {1, 17, 982}) {
    writer.append(std::span(rows.ao).subspan(row * texels, count * texels),
                  std::span(rows.inside).subspan(row * texels, count * texels));
    row += count;
    EXPECT_EQ(writer.rows_appended(), row);
  }
  EXPECT_FALSE(fs::exists(path)) << "the file must appear only on commit";
  writer.commit();
  EXPECT_EQ(writer.info().ao_max, finite_max(rows.ao));

  const TextureFileData data = read_texture_file(path);
  TextureFileInfo expected = info;
  expected.ao_max = finite_max(rows.ao);
  EXPECT_GT(expected.ao_max, 1.2f);
  expect_info_equal(data.info, expected);
  expect_bits_equal(data.ao, rows.ao);
  EXPECT_EQ(data.inside, rows.inside);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"big.exr"});
}

TEST(TextureFile, ExtraKeysComeBackSortedByKey) {
  TempDir dir;
  const std::string path = dir.file("extra.exr");
  TextureFileInfo info = make_info(2, 1);
  info.extra = {{"zeta", "last"}, {"alpha", ""}, {"mid.key with spaces", "a=b, c=d"}};
  write_set(path, info, make_rows(2, 1, 3), {1});
  const TextureFileInfo back = read_texture_info(path);
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"alpha", ""}, {"mid.key with spaces", "a=b, c=d"}, {"zeta", "last"}};
  EXPECT_EQ(back.extra, expected);
}

TEST(TextureFile, AoMaxIsTheLargestFiniteValue) {
  TempDir dir;
  {
    const std::string path = dir.file("inf.exr");
    Rows rows = make_rows(2, 2, 4);
    rows.ao = {0.5f, std::numeric_limits<float>::infinity(), 0.75f, 0.f,
               1e6f, 0.25f, 0.f, 0.f};  // 1e6 is beyond half's range: stored as infinity
    write_set(path, make_info(2, 2), rows, {1, 1});
    const TextureFileData data = read_texture_file(path);
    EXPECT_EQ(data.info.ao_max, 0.75f);
    rows.ao[4] = std::numeric_limits<float>::infinity();
    expect_bits_equal(data.ao, rows.ao);  // infinities are stored as given
  }
  {
    // The sign bit is the inside flag, so a negative value cannot be stored: refused, naming it.
    const std::string path = dir.file("negative.exr");
    Rows rows = make_rows(1, 3, 5);
    rows.ao = {0.5f, -0.25f, 2.f};
    TextureFileWriter writer(path, make_info(1, 3));
    expect_input_error([&] { writer.append(rows.ao, rows.inside); }, {path, "row 1 texel 0", "negative"});
    EXPECT_EQ(writer.rows_appended(), 0u);
  }
  {
    const std::string path = dir.file("none.exr");
    Rows rows = make_rows(1, 1, 6);
    rows.ao = {std::numeric_limits<float>::infinity()};
    write_set(path, make_info(1, 1), rows, {1});
    EXPECT_EQ(read_texture_info(path).ao_max, 0.f);
  }
}

// ---------------------------------------------------------------------------------------------
// The file as OpenEXR sees it

TEST(TextureFile, OpenExrReadsTheDocumentedLayout) {
  TempDir dir;
  const std::string path = dir.file("layout.exr");
  const int res = 4;
  const int n = 5;
  const Rows rows = make_rows(res, n, 7);
  write_set(path, make_info(res, n), rows, {2, 3});

  Imf::InputFile file(path.c_str());
  const Imf::Header& header = file.header();
  EXPECT_EQ(header.compression(), Imf::ZIP_COMPRESSION);
  EXPECT_TRUE(file.isComplete());
  std::vector<std::string> names;
  for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
    names.emplace_back(it.name());
    EXPECT_EQ(it.channel().type, Imf::HALF) << it.name();
  }
  EXPECT_EQ(names, (std::vector<std::string>{"ao"}));
  const Imath::Box2i window = header.dataWindow();
  EXPECT_EQ(window.min.x, 0);
  EXPECT_EQ(window.min.y, 0);
  EXPECT_EQ(window.max.x - window.min.x + 1, res * res);
  EXPECT_EQ(window.max.y - window.min.y + 1, n);

  const auto* format = header.findTypedAttribute<Imf::StringAttribute>("vicinity.format");
  ASSERT_NE(format, nullptr);
  EXPECT_EQ(format->value(), "vicinity-textures 2");
  const auto* particles = header.findTypedAttribute<Imf::StringAttribute>("vicinity.particles");
  ASSERT_NE(particles, nullptr);
  EXPECT_EQ(particles->value(), "5");
  const auto* resolution = header.findTypedAttribute<Imf::IntAttribute>("vicinity.resolution");
  ASSERT_NE(resolution, nullptr);
  EXPECT_EQ(resolution->value(), res);
  const auto* samples = header.findTypedAttribute<Imf::IntAttribute>("vicinity.samples");
  ASSERT_NE(samples, nullptr);
  EXPECT_EQ(samples->value(), 64);
  const auto* seed = header.findTypedAttribute<Imf::StringAttribute>("vicinity.seed");
  ASSERT_NE(seed, nullptr);
  EXPECT_EQ(seed->value(), "18446744073709551557");
  const auto* gamma = header.findTypedAttribute<Imf::FloatAttribute>("vicinity.gamma");
  ASSERT_NE(gamma, nullptr);
  EXPECT_EQ(gamma->value(), 2.2f);
  const auto* hash = header.findTypedAttribute<Imf::StringAttribute>("vicinity.scene_hash");
  ASSERT_NE(hash, nullptr);
  EXPECT_EQ(hash->value(), "0123456789abcdef");
  const auto* crop = header.findTypedAttribute<Imf::StringAttribute>("vicinity.crop");
  ASSERT_NE(crop, nullptr);
  EXPECT_EQ(crop->value(), "box 0,0,0..1,1,1");
  const auto* background = header.findTypedAttribute<Imf::StringAttribute>("vicinity.background");
  ASSERT_NE(background, nullptr);
  EXPECT_EQ(background->value(), "sky up=0,0,1 top=1 bottom=0.2");
  const auto* ao_max = header.findTypedAttribute<Imf::FloatAttribute>("vicinity.ao_max");
  ASSERT_NE(ao_max, nullptr);
  EXPECT_EQ(ao_max->value(), finite_max(rows.ao));
  const auto* extra = header.findTypedAttribute<Imf::StringAttribute>("vicinity.extra.bake.threads");
  ASSERT_NE(extra, nullptr);
  EXPECT_EQ(extra->value(), "16");

  const std::size_t width = std::size_t(res * res);
  std::vector<float> ao(width * n);
  Imf::FrameBuffer frame;  // read as FLOAT: OpenEXR converts, as a stock tool would
  frame.insert("ao", Imf::Slice::Make(Imf::FLOAT, ao.data(), window, sizeof(float), sizeof(float) * width));
  file.setFrameBuffer(frame);
  file.readPixels(window.min.y, window.max.y);
  // Texel (i, j) of particle p is pixel (column j*res + i, row p): its magnitude the value, its sign
  // the inside flag.
  for (int p = 0; p < n; ++p)
    for (int j = 0; j < res; ++j)
      for (int i = 0; i < res; ++i) {
        const std::size_t pixel = std::size_t(p) * width + std::size_t(j * res + i);
        const std::size_t texel = std::size_t(p) * width + std::size_t(j) * std::size_t(res) + std::size_t(i);
        ASSERT_EQ(std::abs(ao[pixel]), rows.ao[texel]);
        ASSERT_EQ(std::signbit(ao[pixel]), rows.inside[texel] == 1) << pixel;
      }
}

// ---------------------------------------------------------------------------------------------
// Streaming read and header-only read

TEST(TextureFile, StreamingReadDeliversRowsInOrderInChunks) {
  TempDir dir;
  const std::string path = dir.file("stream.exr");
  const int res = 3;
  const Rows rows = make_rows(res, 50, 8);
  write_set(path, make_info(res, 50), rows, {50});

  std::vector<std::uint64_t> firsts;
  std::vector<std::size_t> counts;
  Rows back;
  read_texture_rows(path, 7,
                    [&](std::uint64_t first, std::size_t count, std::span<const float> ao,
                        std::span<const std::uint8_t> inside) {
                      firsts.push_back(first);
                      counts.push_back(count);
                      EXPECT_EQ(ao.size(), count * 9);
                      EXPECT_EQ(inside.size(), count * 9);
                      back.ao.insert(back.ao.end(), ao.begin(), ao.end());
                      back.inside.insert(back.inside.end(), inside.begin(), inside.end());
                    });
  EXPECT_EQ(firsts, (std::vector<std::uint64_t>{0, 7, 14, 21, 28, 35, 42, 49}));
  EXPECT_EQ(counts, (std::vector<std::size_t>{7, 7, 7, 7, 7, 7, 7, 1}));
  expect_bits_equal(back.ao, rows.ao);
  EXPECT_EQ(back.inside, rows.inside);

  // A chunk larger than the set gives it in one call; a chunk of 0 is refused.
  int calls = 0;
  read_texture_rows(path, std::size_t(1) << 40, [&](std::uint64_t first, std::size_t count, auto, auto) {
    ++calls;
    EXPECT_EQ(first, 0u);
    EXPECT_EQ(count, 50u);
  });
  EXPECT_EQ(calls, 1);
  expect_input_error([&] { read_texture_rows(path, 0, [](auto, auto, auto, auto) {}); }, {path});
}

TEST(TextureFile, ExceptionsFromTheRowCallbackPassThroughUnchanged) {
  TempDir dir;
  const std::string path = dir.file("callback.exr");
  write_set(path, make_info(2, 4), make_rows(2, 4, 9), {4});
  EXPECT_THROW(read_texture_rows(path, 1, [](auto, auto, auto, auto) { throw std::logic_error("mine"); }),
               std::logic_error);
}

TEST(TextureFile, ReadTextureInfoGivesTheHeader) {
  TempDir dir;
  const std::string path = dir.file("info.exr");
  const Rows rows = make_rows(5, 11, 10);
  write_set(path, make_info(5, 11), rows, {4, 7});
  TextureFileInfo expected = make_info(5, 11);
  expected.ao_max = finite_max(rows.ao);
  expect_info_equal(read_texture_info(path), expected);
}

// ---------------------------------------------------------------------------------------------
// Atomic commit and cleanup

TEST(TextureFile, CommitWithTooFewRowsThrowsAndLeavesNothing) {
  TempDir dir;
  const std::string path = dir.file("short.exr");
  const Rows rows = make_rows(4, 5, 11);
  {
    TextureFileWriter writer(path, make_info(4, 5));
    writer.append(std::span(rows.ao).first(3 * 16), std::span(rows.inside).first(3 * 16));
    expect_input_error([&] { writer.commit(); }, {path, "3 of 5"});
    EXPECT_TRUE(dir.entries().empty());
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(TextureFile, AppendingMoreRowsThanParticlesThrows) {
  TempDir dir;
  const std::string path = dir.file("long.exr");
  const Rows rows = make_rows(4, 6, 12);
  TextureFileWriter writer(path, make_info(4, 5));
  writer.append(std::span(rows.ao).first(4 * 16), std::span(rows.inside).first(4 * 16));
  expect_input_error([&] { writer.append(std::span(rows.ao).subspan(4 * 16), std::span(rows.inside).subspan(4 * 16)); },
                     {path, "6 rows", "5 particles"});
  // The refused chunk was not appended: one more row completes the set.
  EXPECT_EQ(writer.rows_appended(), 4u);
  writer.append(std::span(rows.ao).subspan(4 * 16, 16), std::span(rows.inside).subspan(4 * 16, 16));
  writer.commit();
  EXPECT_EQ(read_texture_info(path).particles, 5u);
}

// Using a committed writer again is the caller's bug, not the user's: a CHECK, not an InputError.
TEST(TextureFileDeathTest, CommittingTwiceOrAppendingAfterCommitIsACheck) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // OpenEXR's thread pool may be running
  TempDir dir;
  const std::string path = dir.file("twice.exr");
  const Rows rows = make_rows(2, 1, 12);
  TextureFileWriter writer(path, make_info(2, 1));
  writer.append(rows.ao, rows.inside);
  writer.commit();
  EXPECT_DEATH(writer.commit(), "CHECK failed: !committed_");
  EXPECT_DEATH(writer.append(rows.ao, rows.inside), "CHECK failed: !committed_");
  EXPECT_EQ(read_texture_info(path).particles, 1u);  // the file stays as committed
}

TEST(TextureFile, WriterDestroyedWithoutCommitLeavesNothing) {
  TempDir dir;
  const std::string path = dir.file("abandoned.exr");
  const Rows rows = make_rows(8, 100, 13);
  {
    TextureFileWriter writer(path, make_info(8, 100));
    writer.append(rows.ao, rows.inside);
    EXPECT_TRUE(dir.entries().empty()) << "nothing is visible before commit";
  }
  EXPECT_TRUE(dir.entries().empty());

  // An old file at the path is left as it was.
  write_all(path, "old content");
  {
    TextureFileWriter writer(path, make_info(8, 100));
    writer.append(rows.ao, rows.inside);
  }
  EXPECT_EQ(read_all(path), "old content");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"abandoned.exr"});
}

TEST(TextureFile, CommitReplacesAnOldFile) {
  TempDir dir;
  const std::string path = dir.file("replace.exr");
  write_all(path, "old content");
  const Rows rows = make_rows(2, 3, 14);
  write_set(path, make_info(2, 3), rows, {3});
  const TextureFileData data = read_texture_file(path);
  expect_bits_equal(data.ao, rows.ao);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"replace.exr"});
  EXPECT_EQ(fs::status(path).permissions() & fs::perms::owner_read, fs::perms::owner_read);
}

TEST(TextureFile, UnwritableDirectoryIsAnInputError) {
  TempDir dir;
  const std::string path = dir.file("missing-dir/t.exr");
  expect_input_error([&] { TextureFileWriter writer(path, make_info(4, 1)); }, {path, "cannot create file"});
}

// ---------------------------------------------------------------------------------------------
// Refused input to the writer

TEST(TextureFile, NanInAoIsRefusedOnAppend) {
  TempDir dir;
  const std::string path = dir.file("nan.exr");
  Rows rows = make_rows(2, 2, 15);
  TextureFileWriter writer(path, make_info(2, 2));
  Rows bad = rows;
  bad.ao[6] = std::numeric_limits<float>::quiet_NaN();
  expect_input_error([&] { writer.append(bad.ao, bad.inside); }, {path, "row 1 texel 2", "NaN"});
  EXPECT_EQ(writer.rows_appended(), 0u);
  writer.append(rows.ao, rows.inside);  // the writer is still usable
  writer.commit();
  expect_bits_equal(read_texture_file(path).ao, rows.ao);
}

TEST(TextureFile, MalformedChunksAreRefused) {
  TempDir dir;
  const std::string path = dir.file("chunks.exr");
  Rows rows = make_rows(2, 2, 16);
  TextureFileWriter writer(path, make_info(2, 2));
  expect_input_error([&] { writer.append(rows.ao, std::span(rows.inside).first(7)); }, {path, "8 ao values but 7"});
  expect_input_error([&] { writer.append(std::span(rows.ao).first(6), std::span(rows.inside).first(6)); },
                     {path, "not whole rows of 4"});
  rows.inside[3] = 2;
  expect_input_error([&] { writer.append(rows.ao, rows.inside); }, {path, "inside flag is 2"});
  EXPECT_EQ(writer.rows_appended(), 0u);
}

TEST(TextureFile, InvalidHeadersAreRefusedByTheWriter) {
  TempDir dir;
  const std::string path = dir.file("info.exr");
  const auto refused = [&](const std::function<void(TextureFileInfo&)>& change, std::string part) {
    TextureFileInfo info = make_info(4, 3);
    change(info);
    expect_input_error([&] { TextureFileWriter writer(path, info); }, {path, part});
  };
  refused([](TextureFileInfo& i) { i.particles = 0; }, "at least one particle");
  refused([](TextureFileInfo& i) { i.particles = 2147483648ull; }, "at most 2147483647 rows");
  refused([](TextureFileInfo& i) { i.resolution = 0; }, "resolution 0");
  refused([](TextureFileInfo& i) { i.resolution = 46341; }, "too large");
  refused([](TextureFileInfo& i) { i.samples = 0; }, "sample count 0");
  refused([](TextureFileInfo& i) { i.gamma = std::numeric_limits<float>::quiet_NaN(); }, "gamma");
  refused([](TextureFileInfo& i) { i.extra.emplace_back("bake.dilate", "3"); }, "'bake.dilate' appears more than once");
  refused([](TextureFileInfo& i) { i.extra.emplace_back("", "3"); }, "empty");
  refused([](TextureFileInfo& i) { i.extra.emplace_back(std::string(241, 'k'), "3"); }, "longer than 240 bytes");
  EXPECT_TRUE(dir.entries().empty());

  // The longest allowed key survives the trip.
  TextureFileInfo info = make_info(1, 1);
  info.extra = {{std::string(240, 'k'), "v"}};
  write_set(path, info, make_rows(1, 1, 17), {1});
  EXPECT_EQ(read_texture_info(path).extra, info.extra);
}

// ---------------------------------------------------------------------------------------------
// Header matching

TEST(TextureFile, CheckTextureMatchAcceptsTheRightSetAndNamesWhatDiffers) {
  TempDir dir;
  const std::string path = dir.file("match.exr");
  write_set(path, make_info(2, 5), make_rows(2, 5, 18), {5});
  const TextureFileInfo info = read_texture_info(path);
  EXPECT_NO_THROW(check_texture_match(path, info, 0x0123456789abcdefull, "box 0,0,0..1,1,1", 5));

  const auto message = [&](std::uint64_t hash, const std::string& crop, std::uint64_t particles) {
    try {
      check_texture_match(path, info, hash, crop, particles);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(0xffull, "box 0,0,0..1,1,1", 5),
            "textures in " + path + " were baked for another scene (hash 0123456789abcdef, this scene 00000000000000ff)");
  EXPECT_EQ(message(0x0123456789abcdefull, "all", 5),
            "textures in " + path + " were baked for crop 'box 0,0,0..1,1,1', not 'all'");
  EXPECT_EQ(message(0x0123456789abcdefull, "box 0,0,0..1,1,1", 7),
            "textures in " + path + " hold 5 particles, the crop selects 7");
}

// ---------------------------------------------------------------------------------------------
// Bad files

TEST(TextureFile, FilesThatAreNotOpenExrAreInputErrors) {
  TempDir dir;
  const std::string missing = dir.file("missing.exr");
  expect_input_error([&] { read_texture_file(missing); }, {missing, "cannot open file"});
  expect_input_error([&] { read_texture_info(missing); }, {missing, "cannot open file"});
  const std::string directory = dir.file("a-directory.exr");
  fs::create_directories(directory);
  expect_input_error([&] { read_texture_info(directory); }, {directory, "directory"});
  for (const std::string& content : {std::string(), std::string("v"), std::string("\x89PNG\r\n\x1a\n....", 12),
                                     std::string("ao,inside\n0.5,1\n")}) {
    const std::string path = dir.file("not-exr.exr");
    write_all(path, content);
    expect_input_error([&] { read_texture_file(path); }, {path, "not an OpenEXR file"});
    expect_input_error([&] { read_texture_info(path); }, {path, "not an OpenEXR file"});
  }
}

TEST(TextureFile, AnOrdinaryExrIsNotATextureFile) {
  TempDir dir;
  const std::string path = dir.file("ordinary.exr");
  {
    Imf::Header header(16, 3);
    header.channels().insert("R", Imf::Channel(Imf::FLOAT));
    std::vector<float> r(16 * 3, 0.5f);
    Imf::FrameBuffer frame;
    frame.insert("R", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(r.data()), sizeof(float), 16 * sizeof(float)));
    Imf::OutputFile out(path.c_str(), header);
    out.setFrameBuffer(frame);
    out.writePixels(3);
  }
  expect_input_error([&] { read_texture_file(path); }, {path, "not a Vicinity texture file"});
  expect_input_error([&] { read_texture_info(path); }, {path, "not a Vicinity texture file"});
  expect_input_error([&] { read_texture_rows(path, 1, [](auto, auto, auto, auto) {}); },
                     {path, "not a Vicinity texture file"});
}

TEST(TextureFile, TruncatedAndCorruptFilesAreInputErrors) {
  TempDir dir;
  const std::string good = dir.file("good.exr");
  const Rows rows = make_rows(4, 40, 19);
  write_set(good, make_info(4, 40), rows, {40});
  const std::string bytes = read_all(good);
  ASSERT_GT(bytes.size(), 1000u);

  const std::string path = dir.file("bad.exr");
  for (std::size_t length = 0; length < bytes.size(); length += 7) {
    write_all(path, bytes.substr(0, length));
    expect_input_error([&] { read_texture_file(path); }, {path});
  }
  // Flipped bytes anywhere: either caught as an error or (in the pixel data, which ZIP's checksum
  // protects) read as some other values; never a crash or another exception type.
  for (std::size_t at = 0; at < bytes.size(); at += 5) {
    std::string corrupt = bytes;
    corrupt[at] = static_cast<char>(corrupt[at] ^ 0x5a);
    write_all(path, corrupt);
    try {
      read_texture_file(path);
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "byte " << at << ": not an InputError: " << e.what();
    }
  }
}

TEST(TextureFile, HeaderVariantsAreRefusedWithClearMessages) {
  TempDir dir;
  const std::string path = dir.file("variant.exr");
  const auto refused = [&](const std::function<void(Imf::Header&)>& mutate, std::initializer_list<std::string> parts,
                           int res = 4, int particles = 3) {
    write_variant(path, res, particles, mutate);
    expect_input_error([&] { read_texture_info(path); }, parts);
    expect_input_error([&] { read_texture_file(path); }, parts);
  };
  // The unmodified variant is a valid file: the refusals below are each one change's doing.
  write_variant(path, 4, 3, [](Imf::Header&) {});
  EXPECT_EQ(read_texture_file(path).ao, std::vector<float>(48, 0.25f));

  refused([](Imf::Header& h) { remove(h, "vicinity.format"); }, {path, "not a Vicinity texture file"});
  refused([](Imf::Header& h) { set(h, "vicinity.format", Imf::IntAttribute(1)); },
          {path, "not a Vicinity texture file", "type int"});
  refused([](Imf::Header& h) { set(h, "vicinity.format", Imf::StringAttribute("pbrt 1")); },
          {path, "not a Vicinity texture file", "'pbrt 1'"});
  refused([](Imf::Header& h) { set(h, "vicinity.format", Imf::StringAttribute("vicinity-textures 3")); },
          {path, "'vicinity-textures 3' is not supported", "reads 'vicinity-textures 1' to 'vicinity-textures 2'"});
  refused([](Imf::Header& h) { set(h, "vicinity.format", Imf::StringAttribute("vicinity-textures 0")); },
          {path, "'vicinity-textures 0' is not supported"});
  // Version 2 has no `inside` channel, and its `ao` must be HALF (the sign bit is the flag).
  refused([](Imf::Header& h) { set(h, "vicinity.format", Imf::StringAttribute("vicinity-textures 2")); },
          {path, "channel 'ao' is not HALF"});
  refused([](Imf::Header& h) { remove(h, "vicinity.resolution"); }, {path, "'vicinity.resolution' is missing"});
  refused([](Imf::Header& h) { set(h, "vicinity.resolution", Imf::FloatAttribute(4.f)); },
          {path, "'vicinity.resolution' has type float, expected int"});
  refused([](Imf::Header& h) { set(h, "vicinity.particles", Imf::StringAttribute("3x")); },
          {path, "'vicinity.particles' is '3x'"});
  refused([](Imf::Header& h) { set(h, "vicinity.particles", Imf::StringAttribute("-3")); },
          {path, "'vicinity.particles' is '-3'"});
  refused([](Imf::Header& h) { set(h, "vicinity.particles", Imf::StringAttribute("99999999999999999999")); },
          {path, "'vicinity.particles'"});
  refused([](Imf::Header& h) { set(h, "vicinity.particles", Imf::StringAttribute("4")); },
          {path, "3 rows", "'vicinity.particles' is 4"});
  refused([](Imf::Header& h) { set(h, "vicinity.seed", Imf::StringAttribute("")); }, {path, "'vicinity.seed'"});
  refused([](Imf::Header& h) { set(h, "vicinity.scene_hash", Imf::StringAttribute("ff")); },
          {path, "'vicinity.scene_hash' is 'ff', not 16 hex digits"});
  refused([](Imf::Header& h) { set(h, "vicinity.scene_hash", Imf::StringAttribute("000000000000000g")); },
          {path, "not 16 hex digits"});
  refused([](Imf::Header& h) { set(h, "vicinity.crop", Imf::IntAttribute(0)); },
          {path, "'vicinity.crop' has type int, expected string"});
  refused([](Imf::Header& h) { set(h, "vicinity.ao_max", Imf::FloatAttribute(std::numeric_limits<float>::infinity())); },
          {path, "ao_max"});
  refused([](Imf::Header& h) { set(h, "vicinity.extra.x", Imf::IntAttribute(1)); },
          {path, "'vicinity.extra.x' has type int"});
  refused([](Imf::Header& h) { h.channels() = Imf::ChannelList(); h.channels().insert("ao", Imf::Channel(Imf::FLOAT)); },
          {path, "no 'inside' channel", "version 1"});
  refused([](Imf::Header& h) {
            set(h, "vicinity.format", Imf::StringAttribute("vicinity-textures 2"));
            h.channels() = Imf::ChannelList();
            h.channels().insert("inside", Imf::Channel(Imf::HALF));
          },
          {path, "no 'ao' channel", "version 2"});
  refused([](Imf::Header& h) { h.channels() = Imf::ChannelList(); h.channels().insert("inside", Imf::Channel(Imf::FLOAT)); },
          {path, "no 'ao' channel"});
  // Width not a square, a square of the wrong resolution, height not the particle count.
  refused([](Imf::Header& h) { h.dataWindow() = h.displayWindow() = Imath::Box2i({0, 0}, {14, 2}); },
          {path, "width 15 is not the square"});
  refused([](Imf::Header& h) { h.dataWindow() = h.displayWindow() = Imath::Box2i({0, 0}, {24, 2}); },
          {path, "resolution 5", "'vicinity.resolution' is 4"});
  refused([](Imf::Header& h) { h.dataWindow() = h.displayWindow() = Imath::Box2i({0, 0}, {15, 1}); },
          {path, "2 rows", "'vicinity.particles' is 3"});
  refused([](Imf::Header& h) { set(h, "vicinity.resolution", Imf::IntAttribute(0)); }, {path, "resolution 0"});
}

TEST(TextureFile, FilesFromOtherWritersAreReadToo) {
  TempDir dir;
  const std::string path = dir.file("other.exr");
  // HALF channels, another compression, extra channels and a data window away from the origin.
  write_variant(path, 2, 3, [](Imf::Header& h) {
    h.compression() = Imf::PIZ_COMPRESSION;
    h.channels() = Imf::ChannelList();
    h.channels().insert("ao", Imf::Channel(Imf::HALF));
    h.channels().insert("inside", Imf::Channel(Imf::HALF));
    h.channels().insert("notes", Imf::Channel(Imf::FLOAT));
    h.dataWindow() = Imath::Box2i({10, -5}, {13, -3});
  });
  const TextureFileData data = read_texture_file(path);
  EXPECT_EQ(data.ao, std::vector<float>(12, 0.25f));
  EXPECT_EQ(data.inside, std::vector<std::uint8_t>(12, 0));
}

TEST(TextureFile, NanInAFileIsRefusedOnRead) {
  TempDir dir;
  const std::string path = dir.file("nan.exr");
  write_variant(path, 2, 3, [](Imf::Header& h) { set(h, "vicinity.ao_max", Imf::FloatAttribute(0.f)); },
                std::numeric_limits<float>::quiet_NaN());
  expect_input_error([&] { read_texture_file(path); }, {path, "row 0 texel 0: ao is NaN"});
}

// ---------------------------------------------------------------------------------------------
// Files in the layout before version 2 ("vicinity-textures 1": FLOAT ao and inside)

// Writes `rows` as a version 1 writer did: FLOAT `ao` (inside texels positive), FLOAT `inside`, ZIP.
void write_version1(const std::string& path, const TextureFileInfo& info, const Rows& rows) {
  write_variant(path, info.resolution, static_cast<int>(info.particles), [&](Imf::Header& h) {
    set(h, "vicinity.ao_max", Imf::FloatAttribute(finite_max(rows.ao)));
  });
  // Rewritten with the rows' values (write_variant fills constants).
  Imf::Header header = Imf::InputFile(path.c_str()).header();
  const std::size_t n = rows.ao.size();
  std::vector<float> inside(n);
  for (std::size_t k = 0; k < n; ++k) inside[k] = rows.inside[k] ? 1.f : 0.f;
  const Imath::Box2i window = header.dataWindow();
  const std::size_t width = info.texels_per_row();
  Imf::FrameBuffer frame;
  frame.insert("ao", Imf::Slice::Make(Imf::FLOAT, rows.ao.data(), window, sizeof(float), sizeof(float) * width));
  frame.insert("inside", Imf::Slice::Make(Imf::FLOAT, inside.data(), window, sizeof(float), sizeof(float) * width));
  Imf::OutputFile out(path.c_str(), header);
  out.setFrameBuffer(frame);
  out.writePixels(static_cast<int>(info.particles));
}

TEST(TextureFile, Version1FilesStillLoadBitForBit) {
  TempDir dir;
  const std::string path = dir.file("v1.exr");
  const TextureFileInfo info = make_info(4, 30);
  Rows rows = make_rows(4, 30, 21);
  for (std::size_t k = 0; k < rows.ao.size(); k += 3) rows.ao[k] = 0.1f + 1e-7f * static_cast<float>(k);  // not halves
  write_version1(path, info, rows);

  const TextureFileData data = read_texture_file(path);
  EXPECT_EQ(data.info.format_version, 1);
  expect_bits_equal(data.ao, rows.ao);  // FLOAT, as written
  EXPECT_EQ(data.inside, rows.inside);
  // The half read gives the values rounded to half, the inside flag as sign bit.
  std::size_t seen = 0;
  read_texture_half_chunks(path, 7, [&](const TextureHalfRows& chunk) {
    for (std::size_t k = 0; k < chunk.ao.size(); ++k, ++seen) {
      const std::uint16_t bits = chunk.ao[k];
      ASSERT_EQ((bits & 0x8000u) != 0, rows.inside[seen] == 1) << seen;
      half h;
      h.setBits(static_cast<std::uint16_t>(bits & 0x7fffu));
      ASSERT_EQ(static_cast<float>(h), stored_texture_value(rows.ao[seen])) << seen;
    }
  });
  EXPECT_EQ(seen, rows.ao.size());
}

TEST(TextureFile, HalfChunksOfAVersion2FileAreItsBitsWithTheInsideFlagAsSign) {
  TempDir dir;
  const std::string path = dir.file("half.exr");
  TextureFileInfo info = make_info(3, 20);
  info.light = TextureFileInfo::Light{{0.f, 1.f, 0.f}, 1.f, 0.f};
  const Rows rows = make_rows(3, 20, 22);
  std::vector<float> light(rows.ao.size());
  for (std::size_t k = 0; k < light.size(); ++k) light[k] = stored_texture_value(static_cast<float>(k % 5) * 0.2f);
  {
    TextureFileWriter writer(path, info);
    writer.append(rows.ao, rows.inside, light);
    writer.commit();
  }
  std::vector<std::uint64_t> firsts;
  std::size_t seen = 0;
  read_texture_half_chunks(path, 8, [&](const TextureHalfRows& chunk) {
    firsts.push_back(chunk.first_row);
    ASSERT_EQ(chunk.ao.size(), chunk.count * 9);
    ASSERT_EQ(chunk.light.size(), chunk.count * 9);
    for (std::size_t k = 0; k < chunk.ao.size(); ++k, ++seen) {
      ASSERT_EQ(chunk.ao[k], static_cast<std::uint16_t>(half(rows.ao[seen]).bits() | (rows.inside[seen] ? 0x8000u : 0u)));
      ASSERT_EQ(chunk.light[k], half(light[seen]).bits());
    }
  });
  EXPECT_EQ(firsts, (std::vector<std::uint64_t>{0, 8, 16}));
  EXPECT_EQ(seen, rows.ao.size());
}

// Every compression the writer offers gives a file OpenEXR and the readers open; the lossless ones
// give back the same rows.
TEST(TextureFile, EveryCompressionWritesAReadableFile) {
  TempDir dir;
  const Rows rows = make_rows(4, 40, 23);
  for (TextureCompression c : {TextureCompression::none, TextureCompression::rle, TextureCompression::zips,
                               TextureCompression::zip, TextureCompression::piz, TextureCompression::b44}) {
    const std::string path = dir.file("c" + std::to_string(static_cast<int>(c)) + ".exr");
    {
      TextureFileWriter writer(path, make_info(4, 40), c);
      writer.append(rows.ao, rows.inside);
      writer.commit();
    }
    const TextureFileData data = read_texture_file(path);
    ASSERT_EQ(data.ao.size(), rows.ao.size());
    if (c == TextureCompression::b44) continue;  // lossy
    expect_bits_equal(data.ao, rows.ao);
    EXPECT_EQ(data.inside, rows.inside);
  }
}

// ---------------------------------------------------------------------------------------------
// Baked direct light: the optional `light` channel

TEST(TextureFile, LightChannelRoundTripIsHalfExactAndStockReadersSeeIt) {
  TempDir dir;
  const std::string path = dir.file("light.exr");
  const int res = 4, n = 3;
  TextureFileInfo info = make_info(res, n);
  info.light = TextureFileInfo::Light{{0.f, 0.f, 2.f}, 0.75f, 99.f};  // max is the writer's
  const Rows rows = make_rows(res, n, 5);
  std::vector<float> light(rows.ao.size());
  for (std::size_t k = 0; k < light.size(); ++k) light[k] = stored_texture_value(0.75f * static_cast<float>(k % 7) / 7.f);
  light[5] = std::ldexp(1.f, -24);  // the smallest half denormal
  {
    TextureFileWriter writer(path, info);
    // The light span must match the ao span.
    expect_input_error([&] { writer.append(rows.ao, rows.inside); }, {path, "light values"});
    writer.append(rows.ao, rows.inside, light);
    writer.commit();
  }
  const TextureFileData data = read_texture_file(path);
  ASSERT_TRUE(data.info.light.has_value());
  expect_bits_equal(data.light, light);
  expect_bits_equal(data.ao, rows.ao);
  EXPECT_EQ(data.info.light->direction, (std::array<float, 3>{0.f, 0.f, 1.f}));  // stored unit length
  EXPECT_EQ(data.info.light->intensity, 0.75f);
  EXPECT_EQ(data.info.light->max, stored_texture_value(0.75f * 6.f / 7.f));

  // OpenEXR itself: a HALF channel `light` and the two documented attributes.
  Imf::InputFile file(path.c_str());
  const Imf::Header& header = file.header();
  const Imf::Channel* channel = header.channels().findChannel("light");
  ASSERT_NE(channel, nullptr);
  EXPECT_EQ(channel->type, Imf::HALF);
  const auto* direction = header.findTypedAttribute<Imf::V3fAttribute>("vicinity.light_direction");
  ASSERT_NE(direction, nullptr);
  EXPECT_EQ(direction->value(), Imath::V3f(0.f, 0.f, 1.f));
  const auto* intensity = header.findTypedAttribute<Imf::FloatAttribute>("vicinity.light_intensity");
  ASSERT_NE(intensity, nullptr);
  EXPECT_EQ(intensity->value(), 0.75f);
  const Imath::Box2i window = header.dataWindow();
  const std::size_t width = std::size_t(res * res);
  std::vector<float> stock(width * n);
  Imf::FrameBuffer frame;
  frame.insert("light", Imf::Slice::Make(Imf::FLOAT, stock.data(), window, sizeof(float), sizeof(float) * width));
  file.setFrameBuffer(frame);
  file.readPixels(window.min.y, window.max.y);
  expect_bits_equal(stock, light);  // same layout as ao
}

TEST(TextureFile, FilesWithoutLightStillLoadWithoutIt) {
  TempDir dir;
  const std::string path = dir.file("old.exr");
  const Rows rows = make_rows(4, 2, 3);
  write_set(path, make_info(4, 2), rows, {2});
  const TextureFileData data = read_texture_file(path);
  EXPECT_FALSE(data.info.light.has_value());
  EXPECT_TRUE(data.light.empty());
  read_texture_chunks(path, 1, [&](const TextureRows& chunk) { EXPECT_TRUE(chunk.light.empty()); });
  // A writer without light refuses light rows.
  TextureFileWriter writer(dir.file("other.exr"), make_info(4, 2));
  expect_input_error([&] { writer.append(rows.ao, rows.inside, rows.ao); }, {"no light channel"});
}

}  // namespace
}  // namespace vicinity
