// ZipChunkReader tests: its byte transforms against the plain loops they replace, and the chunk
// reader against OpenEXR's InputFile on the same files (ZIP and ZIPS, with and without light,
// reads that begin and end inside chunks, chunks stored without compression), and a corrupt
// chunk named by its rows.
#include <gtest/gtest.h>
#include <half.h>
#include <openexr.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "base/InputError.h"
#include "base/TestFiles.h"
#include "math/Rng.h"
#include "textures/TextureFile.h"
#include "textures/ZipBytes.h"

namespace vicinity {
namespace {

using testing::read_all;
using testing::write_all;

struct TempDir : testing::TempDir {
  TempDir() : testing::TempDir("vicinity-zipchunks") {}
};

TEST(ZipBytes, UndoPredictorAndInterleaveMatchThePlainLoops) {
  Rng rng(7);
  for (const std::size_t n : {0u, 1u, 2u, 3u, 15u, 16u, 17u, 31u, 32u, 33u, 34u, 63u, 100u, 1000u, 8191u, 8192u}) {
    std::vector<std::uint8_t> bytes(n);
    for (std::uint8_t& b : bytes) b = static_cast<std::uint8_t>(rng.next_u32());
    std::vector<std::uint8_t> expected = bytes, got = bytes;
    for (std::size_t i = 1; i < n; ++i) expected[i] = static_cast<std::uint8_t>(expected[i - 1] + expected[i] - 128);
    texture_file::zip_bytes::undo_predictor(got.data(), n);
    ASSERT_EQ(got, expected) << "undo_predictor, n = " << n;

    std::vector<std::uint8_t> woven(n, 0), reference(n, 0);
    const std::size_t half_point = (n + 1) / 2;
    for (std::size_t k = 0; k < n; ++k) reference[k] = k % 2 == 0 ? bytes[k / 2] : bytes[half_point + k / 2];
    texture_file::zip_bytes::interleave(bytes.data(), n, woven.data());
    ASSERT_EQ(woven, reference) << "interleave, n = " << n;
  }
}

// Rows of every kind a bake gives: all zero (a buried particle), smooth, noisy, with inside flags,
// and (when `incompressible`) uniformly random finite half values and flags, which deflate cannot
// shrink.
struct Rows {
  std::vector<float> ao, light;
  std::vector<std::uint8_t> inside;
};
Rows make_rows(std::size_t particles, std::size_t texels, bool incompressible, std::uint64_t seed) {
  Rows rows;
  Rng rng(seed);
  for (std::size_t p = 0; p < particles; ++p)
    for (std::size_t t = 0; t < texels; ++t) {
      const auto random_half = [&] {
        half h;
        h.setBits(static_cast<std::uint16_t>(rng.next_u32() % 0x7c00u));
        return static_cast<float>(h);
      };
      float value = 0.f;
      if (incompressible) value = random_half();
      else if (p % 3 == 1) value = 0.5f + 0.4f * static_cast<float>(t) / static_cast<float>(texels);
      else if (p % 3 == 2) value = rng.uniform_float();
      rows.ao.push_back(value);
      rows.inside.push_back((incompressible || p % 3 == 2) && rng.next_u32() % 2 == 0 ? 1 : 0);
      rows.light.push_back(incompressible ? random_half() : static_cast<float>(t % 7) * 0.125f);
    }
  return rows;
}

TextureFileInfo info_for(std::size_t particles, bool light) {
  TextureFileInfo info;
  info.particles = particles;
  info.resolution = 16;
  if (light) info.light = TextureFileInfo::Light{{0.f, 0.f, 1.f}, 1.f, 0.f};
  return info;
}

void write(const std::string& path, const TextureFileInfo& info, const Rows& rows, TextureCompression compression) {
  TextureFileWriter writer(path, info, compression);
  if (info.light) writer.append(rows.ao, rows.inside, rows.light);
  else writer.append(rows.ao, rows.inside);
  writer.commit();
}

// Every row a read delivers, with where each chunk began.
struct HalfRead {
  std::vector<std::uint16_t> ao, light;
  std::vector<std::uint64_t> firsts;
};
HalfRead read_all_rows(const std::string& path, std::size_t chunk_rows, TextureDecoder decoder) {
  HalfRead r;
  read_texture_half_chunks(
      path, chunk_rows,
      [&](const TextureHalfRows& rows) {
        r.firsts.push_back(rows.first_row);
        r.ao.insert(r.ao.end(), rows.ao.begin(), rows.ao.end());
        r.light.insert(r.light.end(), rows.light.begin(), rows.light.end());
      },
      decoder);
  return r;
}

// What a file holds for `rows`: half bits, the inside flag as the sign of `ao`.
std::vector<std::uint16_t> expected_ao(const Rows& rows) {
  std::vector<std::uint16_t> bits;
  for (std::size_t k = 0; k < rows.ao.size(); ++k)
    bits.push_back(static_cast<std::uint16_t>(half(rows.ao[k]).bits() | (rows.inside[k] ? 0x8000u : 0u)));
  return bits;
}

TEST(ZipChunkReader, GivesInputFilesRowsForZipAndZipsWithAndWithoutLight) {
  TempDir dir;
  constexpr std::size_t kParticles = 37;  // 2 whole ZIP chunks and a short last one
  for (const TextureCompression compression : {TextureCompression::zip, TextureCompression::zips})
    for (const bool light : {false, true}) {
      const std::string path = dir.file("rows.exr");
      const Rows rows = make_rows(kParticles, 256, false, 3);
      write(path, info_for(kParticles, light), rows, compression);
      const HalfRead reference = read_all_rows(path, 4096, TextureDecoder::kOpenExr);
      ASSERT_EQ(reference.ao, expected_ao(rows));
      for (const std::size_t chunk_rows : {1u, 5u, 16u, 17u, 37u, 4096u}) {
        SCOPED_TRACE(::testing::Message() << "compression " << static_cast<int>(compression) << ", light " << light << ", chunks of "
                                        << chunk_rows);
        const HalfRead fast = read_all_rows(path, chunk_rows, TextureDecoder::kFastest);
        const HalfRead slow = read_all_rows(path, chunk_rows, TextureDecoder::kOpenExr);
        EXPECT_EQ(fast.firsts, slow.firsts);
        EXPECT_EQ(fast.ao, reference.ao);
        EXPECT_EQ(fast.light, reference.light);
        EXPECT_EQ(fast.light.size(), light ? reference.ao.size() : 0u);
      }
    }
}

// Deflate cannot shrink high-entropy rows, and OpenEXR then stores the chunk's bytes as they are,
// without the predictor and the interleave.
TEST(ZipChunkReader, ReadsChunksStoredWithoutCompression) {
  TempDir dir;
  const std::string path = dir.file("noise.exr");
  const Rows rows = make_rows(40, 256, true, 11);
  write(path, info_for(40, true), rows, TextureCompression::zip);
  exr_context_t core = nullptr;
  ASSERT_EQ(exr_start_read(&core, path.c_str(), nullptr), EXR_ERR_SUCCESS);
  int stored = 0;
  for (int y = 0; y < 40; y += 16) {
    exr_chunk_info_t chunk{};
    ASSERT_EQ(exr_read_scanline_chunk_info(core, 0, y, &chunk), EXR_ERR_SUCCESS);
    stored += chunk.packed_size == chunk.unpacked_size;
  }
  exr_finish(&core);
  ASSERT_GT(stored, 0) << "the test needs a chunk that deflate did not shrink";
  const HalfRead fast = read_all_rows(path, 7, TextureDecoder::kFastest);
  EXPECT_EQ(fast.ao, expected_ao(rows));
  EXPECT_EQ(fast.light, read_all_rows(path, 7, TextureDecoder::kOpenExr).light);
}

TEST(ZipChunkReader, ACorruptChunkIsAnInputErrorNamingTheFileAndItsRows) {
  TempDir dir;
  const std::string path = dir.file("corrupt.exr");
  write(path, info_for(64, false), make_rows(64, 256, false, 5), TextureCompression::zip);
  exr_context_t core = nullptr;
  ASSERT_EQ(exr_start_read(&core, path.c_str(), nullptr), EXR_ERR_SUCCESS);
  exr_chunk_info_t chunk{};
  ASSERT_EQ(exr_read_scanline_chunk_info(core, 0, 32, &chunk), EXR_ERR_SUCCESS);
  exr_finish(&core);
  ASSERT_LT(chunk.packed_size, chunk.unpacked_size);  // deflated, so its checksum guards it
  std::string bytes = read_all(path);
  for (std::uint64_t k = chunk.data_offset + 2; k < chunk.data_offset + chunk.packed_size; k += 3)
    bytes[k] = static_cast<char>(bytes[k] ^ 0x5a);
  write_all(path, bytes);
  try {
    read_all_rows(path, 4096, TextureDecoder::kFastest);
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("rows 32-47"), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace vicinity
