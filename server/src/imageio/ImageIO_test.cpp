// ImageIO tests: PNG and OpenEXR round trips (bit-exact), the files' bytes and headers as the
// libraries' own readers see them, PNG variants read_png must convert, every user error, atomicity.
#include "imageio/ImageIO.h"

#include <gtest/gtest.h>

#include <ImathBox.h>
#include <half.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <png.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "base/InputError.h"
#include "base/TestFiles.h"

namespace vicinity {
namespace {

namespace fs = std::filesystem;

// A directory of its own per test, removed afterwards.
struct TempDir : testing::TempDir {
  TempDir() : testing::TempDir("vicinity-imageio") {}
};

using testing::read_all;
using testing::write_all;

// The message of the InputError that f throws; a failure if it throws anything else or nothing.
template <class F>
std::string input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
    return {};
  } catch (...) {
    ADD_FAILURE() << "expected InputError, got a non-std exception";
    return {};
  }
  ADD_FAILURE() << "expected InputError, nothing was thrown";
  return {};
}

#define EXPECT_INPUT_ERROR_NAMING(statement, path)                                 \
  do {                                                                             \
    const std::string message_ = input_error_of([&] { statement; });               \
    EXPECT_NE(message_.find(path), std::string::npos) << "message: " << message_; \
  } while (false)

std::vector<std::uint8_t> gradient(int width, int height) {
  std::vector<std::uint8_t> rgb;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      rgb.push_back(static_cast<std::uint8_t>(x * 4));
      rgb.push_back(static_cast<std::uint8_t>(y * 5));
      rgb.push_back(static_cast<std::uint8_t>((x * y + 7) & 255));
    }
  return rgb;
}

std::uint32_t bits(float f) { return std::bit_cast<std::uint32_t>(f); }
float from_bits(std::uint32_t u) { return std::bit_cast<float>(u); }

std::uint32_t big_endian_u32(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<std::uint8_t>(bytes[at + i]);
  return v;
}

// Decodes with libpng's simplified API, independently of read_png.
std::vector<std::uint8_t> libpng_decode_rgb(const std::string& path, int* width, int* height) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) {
    ADD_FAILURE() << "libpng cannot open " << path << ": " << image.message;
    return {};
  }
  image.format = PNG_FORMAT_RGB;
  std::vector<std::uint8_t> rgb(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr)) {
    ADD_FAILURE() << "libpng cannot decode " << path << ": " << image.message;
    return {};
  }
  *width = static_cast<int>(image.width);
  *height = static_cast<int>(image.height);
  return rgb;
}

// Writes a PNG with libpng's simplified API (gray, alpha, 16-bit, colour-mapped variants).
void write_simplified_png(const std::string& path, png_uint_32 format, png_uint_32 width,
                          png_uint_32 height, const void* pixels, const void* colormap = nullptr,
                          png_uint_32 colormap_entries = 0) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.format = format;
  image.width = width;
  image.height = height;
  image.colormap_entries = colormap_entries;
  ASSERT_TRUE(png_image_write_to_file(&image, path.c_str(), 0, pixels, 0, colormap))
      << image.message;
}

// libpng's classic API, for what the simplified one cannot write (packed gray, Adam7 interlace).
// Only trivially destructible objects live below the setjmp.
bool write_classic_guarded(png_structp png, png_infop info, std::FILE* file, png_uint_32 width,
                           png_uint_32 height, int color_type, int bit_depth, int interlace,
                           png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, file);
  png_set_IHDR(png, info, width, height, bit_depth, color_type, interlace,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  return true;
}

void write_classic_png(const std::string& path, png_uint_32 width, png_uint_32 height,
                       int color_type, int bit_depth, int interlace,
                       std::vector<std::uint8_t> packed) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  ASSERT_NE(file, nullptr);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  const std::size_t row_bytes = packed.size() / height;
  std::vector<png_bytep> rows;
  for (png_uint_32 y = 0; y < height; ++y) rows.push_back(packed.data() + y * row_bytes);
  const bool ok = write_classic_guarded(png, info, file, width, height, color_type, bit_depth,
                                        interlace, rows.data());
  png_destroy_write_struct(&png, &info);
  std::fclose(file);
  ASSERT_TRUE(ok);
}

// Values that must survive an EXR round trip bit for bit.
std::vector<float> special_floats() {
  constexpr float inf = std::numeric_limits<float>::infinity();
  return {inf,
          -inf,
          0.0f,
          -0.0f,
          std::numeric_limits<float>::denorm_min(),
          from_bits(0x007fffff),  // largest denormal
          from_bits(0x80000001),  // negative denormal
          std::numeric_limits<float>::min(),
          std::numeric_limits<float>::max(),
          -std::numeric_limits<float>::max(),
          1e30f,
          65504.0f,  // HALF's maximum; FLOAT must not clamp around it either
          65520.0f,  // would become inf as HALF
          1.0f / 3.0f,
          from_bits(0x7fc00000),   // quiet NaN
          from_bits(0x7fc12345)};  // quiet NaN with a payload
}

std::vector<float> channel_values(int width, int height, std::size_t rotate) {
  const std::vector<float> specials = special_floats();
  std::vector<float> values;
  for (std::size_t i = 0; i < std::size_t(width) * height; ++i)
    values.push_back(i < specials.size() * 2 ? specials[(i + rotate) % specials.size()]
                                             : static_cast<float>(i) * 0.125f);
  return values;
}

void expect_same_bits(const std::vector<float>& expected, const std::vector<float>& actual,
                      const std::string& what) {
  ASSERT_EQ(expected.size(), actual.size()) << what;
  for (std::size_t i = 0; i < expected.size(); ++i)
    EXPECT_EQ(bits(expected[i]), bits(actual[i])) << what << " value " << i;
}

// R, G, B and a depth channel Z with +inf background, as the renderer writes them.
struct RgbzBuffers {
  std::vector<float> r, g, b, z;
  std::array<ExrChannel, 4> channels() const {
    return {ExrChannel{"R", r}, ExrChannel{"G", g}, ExrChannel{"B", b}, ExrChannel{"Z", z}};
  }
};

RgbzBuffers rgbz(int width, int height) {
  return {channel_values(width, height, 0), channel_values(width, height, 3),
          channel_values(width, height, 7), channel_values(width, height, 11)};
}

// ---------------------------------------------------------------------------------------------
// PNG

TEST(ImageIO, PngRoundTripOfGradientIsExact) {
  TempDir dir;
  const std::string path = dir.file("gradient.png");
  const std::vector<std::uint8_t> rgb = gradient(64, 48);
  write_png(path, 64, 48, rgb);

  const Rgb8Image image = read_png(path);
  EXPECT_EQ(image.width, 64);
  EXPECT_EQ(image.height, 48);
  EXPECT_EQ(image.rgb, rgb);

  int width = 0, height = 0;
  EXPECT_EQ(libpng_decode_rgb(path, &width, &height), rgb);  // libpng itself agrees
  EXPECT_EQ(width, 64);
  EXPECT_EQ(height, 48);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"gradient.png"});
}

TEST(ImageIO, PngStartsWithSignatureAndIhdr) {
  TempDir dir;
  const std::string path = dir.file("wide.png");
  write_png(path, 300, 7, gradient(300, 7));
  const std::string bytes = read_all(path);
  ASSERT_GE(bytes.size(), 33u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(big_endian_u32(bytes, 8), 13u);  // IHDR's length
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  EXPECT_EQ(big_endian_u32(bytes, 16), 300u);             // width
  EXPECT_EQ(big_endian_u32(bytes, 20), 7u);               // height
  EXPECT_EQ(static_cast<std::uint8_t>(bytes[24]), 8);     // bit depth
  EXPECT_EQ(static_cast<std::uint8_t>(bytes[25]), 2);     // colour type: truecolour RGB
  EXPECT_EQ(static_cast<std::uint8_t>(bytes[26]), 0);     // compression
  EXPECT_EQ(static_cast<std::uint8_t>(bytes[27]), 0);     // filter method
  EXPECT_EQ(static_cast<std::uint8_t>(bytes[28]), 0);     // not interlaced
  const auto* ihdr = reinterpret_cast<const Bytef*>(bytes.data() + 12);
  EXPECT_EQ(big_endian_u32(bytes, 29), crc32(0, ihdr, 17));  // type + data
  EXPECT_NE(bytes.find("sRGB"), std::string::npos);
  EXPECT_EQ(bytes.substr(bytes.size() - 8, 4), "IEND");
}

TEST(ImageIO, PngOneByOneAndNonSquare) {
  TempDir dir;
  const std::vector<std::uint8_t> one = {12, 200, 255};
  write_png(dir.file("one.png"), 1, 1, one);
  const Rgb8Image a = read_png(dir.file("one.png"));
  EXPECT_EQ(a.width, 1);
  EXPECT_EQ(a.height, 1);
  EXPECT_EQ(a.rgb, one);

  std::vector<std::uint8_t> rgb;  // each pixel says where it is, so a transposition shows
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 7; ++x)
      for (int c = 0; c < 3; ++c) rgb.push_back(static_cast<std::uint8_t>(100 * c + 10 * y + x));
  write_png(dir.file("seven.png"), 7, 3, rgb);
  const Rgb8Image b = read_png(dir.file("seven.png"));
  EXPECT_EQ(b.width, 7);
  EXPECT_EQ(b.height, 3);
  EXPECT_EQ(b.rgb, rgb);
  int width = 0, height = 0;
  EXPECT_EQ(libpng_decode_rgb(dir.file("seven.png"), &width, &height), rgb);
  EXPECT_EQ(width, 7);
  EXPECT_EQ(height, 3);
}

TEST(ImageIO, PngReadConvertsGrayAndGrayAlpha) {
  TempDir dir;
  const std::vector<std::uint8_t> gray = {0, 17, 128, 255, 3, 99};
  write_simplified_png(dir.file("gray.png"), PNG_FORMAT_GRAY, 3, 2, gray.data());
  const Rgb8Image g = read_png(dir.file("gray.png"));
  ASSERT_EQ(g.width, 3);
  ASSERT_EQ(g.height, 2);
  std::vector<std::uint8_t> expected;
  for (std::uint8_t v : gray) expected.insert(expected.end(), {v, v, v});
  EXPECT_EQ(g.rgb, expected);

  const std::vector<std::uint8_t> gray_alpha = {0, 255, 17, 0, 128, 10, 255, 128, 3, 1, 99, 200};
  write_simplified_png(dir.file("ga.png"), PNG_FORMAT_GA, 3, 2, gray_alpha.data());
  EXPECT_EQ(read_png(dir.file("ga.png")).rgb, expected);  // alpha dropped, colour untouched
}

TEST(ImageIO, PngReadDropsAlphaOfRgba) {
  TempDir dir;
  const std::vector<std::uint8_t> rgba = {1, 2, 3, 0, 250, 251, 252, 255, 7, 8, 9, 128};
  write_simplified_png(dir.file("rgba.png"), PNG_FORMAT_RGBA, 3, 1, rgba.data());
  const Rgb8Image image = read_png(dir.file("rgba.png"));
  EXPECT_EQ(image.width, 3);
  EXPECT_EQ(image.height, 1);
  EXPECT_EQ(image.rgb, (std::vector<std::uint8_t>{1, 2, 3, 250, 251, 252, 7, 8, 9}));
}

TEST(ImageIO, PngReadScales16BitTo8Bit) {
  TempDir dir;
  // k * 257 is exactly 8-bit k; 0x00ff and 0xff00 tell rounding (1, 254) from truncation (0, 255).
  // The simplified API writes linear formats as 16-bit samples, unchanged.
  const std::vector<std::uint16_t> rgb16 = {0, 257 * 1, 257 * 128, 65535, 257 * 200, 257 * 17,
                                            0x00ff, 0xff00, 257 * 3};
  write_simplified_png(dir.file("deep.png"), PNG_FORMAT_LINEAR_RGB, 3, 1, rgb16.data());
  EXPECT_EQ(static_cast<std::uint8_t>(read_all(dir.file("deep.png"))[24]), 16);  // really 16-bit
  const Rgb8Image image = read_png(dir.file("deep.png"));
  EXPECT_EQ(image.rgb, (std::vector<std::uint8_t>{0, 1, 128, 255, 200, 17, 1, 254, 3}));

  const std::vector<std::uint16_t> gray16 = {257 * 5, 257 * 250};
  write_simplified_png(dir.file("deepgray.png"), PNG_FORMAT_LINEAR_Y, 1, 2, gray16.data());
  EXPECT_EQ(read_png(dir.file("deepgray.png")).rgb,
            (std::vector<std::uint8_t>{5, 5, 5, 250, 250, 250}));
}

TEST(ImageIO, PngReadExpandsPalettesWithAndWithoutTransparency) {
  TempDir dir;
  // Three entries: libpng packs the indices into 2 bits per pixel.
  const std::vector<std::uint8_t> palette = {255, 0, 0, 0, 255, 0, 10, 20, 30};
  const std::vector<std::uint8_t> indices = {0, 1, 2, 2, 1, 0, 1, 1};
  write_simplified_png(dir.file("pal.png"), PNG_FORMAT_RGB_COLORMAP, 4, 2, indices.data(),
                       palette.data(), 3);
  EXPECT_EQ(static_cast<std::uint8_t>(read_all(dir.file("pal.png"))[25]), 3);  // palette type
  const Rgb8Image image = read_png(dir.file("pal.png"));
  ASSERT_EQ(image.width, 4);
  ASSERT_EQ(image.height, 2);
  std::vector<std::uint8_t> expected;
  for (std::uint8_t i : indices)
    expected.insert(expected.end(), palette.begin() + 3 * i, palette.begin() + 3 * i + 3);
  EXPECT_EQ(image.rgb, expected);

  // With alpha in the colour map the file gets a tRNS chunk, which libpng expands to alpha.
  const std::vector<std::uint8_t> palette_alpha = {255, 0, 0, 0, 0, 255, 0, 128, 10, 20, 30, 255};
  write_simplified_png(dir.file("trns.png"), PNG_FORMAT_RGBA_COLORMAP, 4, 2, indices.data(),
                       palette_alpha.data(), 3);
  EXPECT_NE(read_all(dir.file("trns.png")).find("tRNS"), std::string::npos);
  EXPECT_EQ(read_png(dir.file("trns.png")).rgb, expected);
}

TEST(ImageIO, PngReadExpandsPackedGray) {
  TempDir dir;
  // 1-bit: 10 pixels a row -> 2 bytes; pattern 1011001110 then 0100110001.
  write_classic_png(dir.file("bits.png"), 10, 2, PNG_COLOR_TYPE_GRAY, 1, PNG_INTERLACE_NONE,
                    {0b10110011, 0b10000000, 0b01001100, 0b01000000});
  const std::string pattern = "10110011100100110001";
  std::vector<std::uint8_t> expected;
  for (char c : pattern) {
    const std::uint8_t v = c == '1' ? 255 : 0;
    expected.insert(expected.end(), {v, v, v});
  }
  EXPECT_EQ(read_png(dir.file("bits.png")).rgb, expected);

  // 4-bit: value v becomes v * 17.
  write_classic_png(dir.file("nibbles.png"), 4, 1, PNG_COLOR_TYPE_GRAY, 4, PNG_INTERLACE_NONE,
                    {0x0f, 0x35});
  EXPECT_EQ(read_png(dir.file("nibbles.png")).rgb,
            (std::vector<std::uint8_t>{0, 0, 0, 255, 255, 255, 51, 51, 51, 85, 85, 85}));
}

TEST(ImageIO, PngReadHandlesInterlacedFiles) {
  TempDir dir;
  const std::vector<std::uint8_t> rgb = gradient(13, 11);  // not a multiple of Adam7's 8x8 block
  write_classic_png(dir.file("adam7.png"), 13, 11, PNG_COLOR_TYPE_RGB, 8, PNG_INTERLACE_ADAM7, rgb);
  EXPECT_EQ(static_cast<std::uint8_t>(read_all(dir.file("adam7.png"))[28]), 1);  // interlaced
  const Rgb8Image image = read_png(dir.file("adam7.png"));
  EXPECT_EQ(image.width, 13);
  EXPECT_EQ(image.height, 11);
  EXPECT_EQ(image.rgb, rgb);
}

// ---------------------------------------------------------------------------------------------
// OpenEXR

TEST(ImageIO, ExrRoundTripOfRgbzIsBitExact) {
  TempDir dir;
  const std::string path = dir.file("frame.exr");
  const int width = 9, height = 5;
  const RgbzBuffers in = rgbz(width, height);
  const auto channels = in.channels();
  write_exr(path, width, height, channels);

  const FloatImage image = read_exr(path);
  EXPECT_EQ(image.width, width);
  EXPECT_EQ(image.height, height);
  ASSERT_EQ(image.channels.size(), 4u);
  for (const ExrChannel& c : channels) {
    const std::vector<float>* values = image.find(c.name);
    ASSERT_NE(values, nullptr) << c.name;
    expect_same_bits(std::vector<float>(c.values.begin(), c.values.end()), *values, c.name);
  }
  EXPECT_EQ(image.find("A"), nullptr);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"frame.exr"});
}

TEST(ImageIO, ExrHeaderAsOpenExrSeesIt) {
  TempDir dir;
  const std::string path = dir.file("frame.exr");
  const int width = 7, height = 3;
  const RgbzBuffers in = rgbz(width, height);
  const auto channels = in.channels();
  write_exr(path, width, height, channels);

  Imf::InputFile file(path.c_str());
  EXPECT_TRUE(file.isComplete());
  const Imf::Header& header = file.header();
  std::vector<std::string> names;
  for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
    names.push_back(it.name());
    EXPECT_EQ(it.channel().type, Imf::FLOAT) << it.name();
    EXPECT_EQ(it.channel().xSampling, 1);
    EXPECT_EQ(it.channel().ySampling, 1);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"B", "G", "R", "Z"}));
  const Imath::Box2i data = header.dataWindow();
  EXPECT_EQ(data.min.x, 0);
  EXPECT_EQ(data.min.y, 0);
  EXPECT_EQ(data.max.x, width - 1);
  EXPECT_EQ(data.max.y, height - 1);
  EXPECT_EQ(header.displayWindow(), data);
  EXPECT_EQ(header.compression(), Imf::ZIP_COMPRESSION);
  EXPECT_EQ(header.lineOrder(), Imf::INCREASING_Y);
  EXPECT_FALSE(header.hasTileDescription());  // scanline file

  // Depth read by OpenEXR itself, not by read_exr: +inf and friends come back bit-exact.
  std::vector<float> z(std::size_t(width) * height);
  Imf::FrameBuffer frame;
  frame.insert("Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(z.data()), sizeof(float),
                               sizeof(float) * width));
  file.setFrameBuffer(frame);
  file.readPixels(data.min.y, data.max.y);
  expect_same_bits(in.z, z, "Z via Imf::InputFile");
}

TEST(ImageIO, ExrOneByOneAndNonSquare) {
  TempDir dir;
  const std::vector<float> one = {std::numeric_limits<float>::infinity()};
  const std::array<ExrChannel, 1> z = {ExrChannel{"Z", one}};
  write_exr(dir.file("one.exr"), 1, 1, z);
  const FloatImage a = read_exr(dir.file("one.exr"));
  EXPECT_EQ(a.width, 1);
  EXPECT_EQ(a.height, 1);
  ASSERT_NE(a.find("Z"), nullptr);
  expect_same_bits(one, *a.find("Z"), "1x1");

  std::vector<float> where;  // value 10 * y + x, so a transposition or row flip shows
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 7; ++x) where.push_back(static_cast<float>(10 * y + x));
  const std::array<ExrChannel, 1> channel = {ExrChannel{"depth.Z", where}};
  write_exr(dir.file("seven.exr"), 7, 3, channel);
  const FloatImage b = read_exr(dir.file("seven.exr"));
  EXPECT_EQ(b.width, 7);
  EXPECT_EQ(b.height, 3);
  ASSERT_NE(b.find("depth.Z"), nullptr);
  expect_same_bits(where, *b.find("depth.Z"), "7x3");

  Imf::InputFile file(dir.file("seven.exr").c_str());  // top row first, as OpenEXR sees it
  float row[7] = {};
  Imf::FrameBuffer frame;
  frame.insert("depth.Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(row), sizeof(float), 0));
  file.setFrameBuffer(frame);
  file.readPixels(2);  // y stride 0: each line lands in the same row buffer
  EXPECT_EQ(row[0], 20.0f);
  EXPECT_EQ(row[6], 26.0f);
}

TEST(ImageIO, ExrReadConvertsHalfAndHonoursDataWindowOrigin) {
  TempDir dir;
  const std::string path = dir.file("half.exr");
  // A 3x2 data window at (10,20) inside a larger display window, with a HALF and a FLOAT channel.
  const Imath::Box2i display({0, 0}, {99, 99});
  const Imath::Box2i data({10, 20}, {12, 21});
  Imf::Header header(display, data);
  header.channels().insert("Y", Imf::Channel(Imf::HALF));
  header.channels().insert("Z", Imf::Channel(Imf::FLOAT));
  const std::vector<Imath::half> y = {Imath::half(0.5f), Imath::half(1.0f), Imath::half(-2.0f),
                                      Imath::half(65504.0f), Imath::half(0.0f),
                                      Imath::half(std::numeric_limits<float>::infinity())};
  const std::vector<float> z = {1, 2, 3, 4, 5, 6};
  {
    Imf::OutputFile file(path.c_str(), header);
    Imf::FrameBuffer frame;
    frame.insert("Y", Imf::Slice::Make(Imf::HALF, y.data(), data, sizeof(Imath::half),
                                       3 * sizeof(Imath::half)));
    frame.insert("Z", Imf::Slice::Make(Imf::FLOAT, z.data(), data, sizeof(float), 3 * sizeof(float)));
    file.setFrameBuffer(frame);
    file.writePixels(2);
  }
  const FloatImage image = read_exr(path);
  EXPECT_EQ(image.width, 3);
  EXPECT_EQ(image.height, 2);
  ASSERT_NE(image.find("Y"), nullptr);
  ASSERT_NE(image.find("Z"), nullptr);
  expect_same_bits({0.5f, 1.0f, -2.0f, 65504.0f, 0.0f, std::numeric_limits<float>::infinity()},
                   *image.find("Y"), "Y");
  expect_same_bits(z, *image.find("Z"), "Z");
}

// ---------------------------------------------------------------------------------------------
// User errors: InputError naming the path, nothing else

TEST(ImageIO, WritesIntoMissingOrNonDirectoryFail) {
  TempDir dir;
  const std::vector<std::uint8_t> rgb = gradient(2, 2);
  const std::vector<float> z(4, 1.0f);
  const std::array<ExrChannel, 1> channels = {ExrChannel{"Z", z}};
  write_all(dir.file("plain-file"), "x");
  for (const std::string& parent : {dir.file("no-such-dir"), dir.file("plain-file")}) {
    const std::string png = parent + "/out.png";
    const std::string exr = parent + "/out.exr";
    EXPECT_INPUT_ERROR_NAMING(write_png(png, 2, 2, rgb), png);
    EXPECT_INPUT_ERROR_NAMING(write_exr(exr, 2, 2, channels), exr);
  }
  // A directory where the file should go: the temporary is written, the rename fails.
  fs::create_directory(dir.file("taken.png"));
  EXPECT_INPUT_ERROR_NAMING(write_png(dir.file("taken.png"), 2, 2, rgb), dir.file("taken.png"));
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"plain-file", "taken.png"}));
}

TEST(ImageIO, ReadingMissingFilesOrDirectoriesFails) {
  TempDir dir;
  EXPECT_INPUT_ERROR_NAMING(read_png(dir.file("missing.png")), dir.file("missing.png"));
  EXPECT_INPUT_ERROR_NAMING(read_exr(dir.file("missing.exr")), dir.file("missing.exr"));
  EXPECT_INPUT_ERROR_NAMING(read_png(dir.path().string()), dir.path().string());
  EXPECT_INPUT_ERROR_NAMING(read_exr(dir.path().string()), dir.path().string());
}

TEST(ImageIO, CorruptPngFilesFail) {
  TempDir dir;
  write_png(dir.file("good.png"), 40, 30, gradient(40, 30));
  const std::string good = read_all(dir.file("good.png"));

  std::vector<std::pair<std::string, std::string>> bad = {
      {"empty.png", ""},
      {"text.png", "this is not a PNG file at all\n"},
      {"signature-only.png", good.substr(0, 8)},
      {"truncated-header.png", good.substr(0, 20)},
      {"truncated-data.png", good.substr(0, good.size() / 2)},
      {"no-iend.png", good.substr(0, good.size() - 12)},
  };
  std::string ihdr_crc = good;  // width changed, CRC not
  ihdr_crc[19] = static_cast<char>(ihdr_crc[19] ^ 0x01);
  bad.emplace_back("ihdr-crc.png", ihdr_crc);
  std::string idat_crc = good;  // one compressed byte flipped
  const std::size_t idat = good.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  idat_crc[idat + 10] = static_cast<char>(idat_crc[idat + 10] ^ 0x40);
  bad.emplace_back("idat-crc.png", idat_crc);

  for (const auto& [name, bytes] : bad) {
    SCOPED_TRACE(name);
    write_all(dir.file(name), bytes);
    EXPECT_INPUT_ERROR_NAMING(read_png(dir.file(name)), dir.file(name));
  }
  EXPECT_INPUT_ERROR_NAMING(read_exr(dir.file("good.png")), dir.file("good.png"));
}

TEST(ImageIO, CorruptExrFilesFail) {
  TempDir dir;
  const RgbzBuffers in = rgbz(64, 64);
  const auto channels = in.channels();
  write_exr(dir.file("good.exr"), 64, 64, channels);
  const std::string good = read_all(dir.file("good.exr"));

  std::vector<std::pair<std::string, std::string>> bad = {
      {"empty.exr", ""},
      {"text.exr", "this is not an OpenEXR file at all\n"},
      {"magic-only.exr", good.substr(0, 4)},
      {"truncated-header.exr", good.substr(0, 40)},
      {"truncated-data.exr", good.substr(0, good.size() / 2)},
      {"last-byte-missing.exr", good.substr(0, good.size() - 1)},
  };
  std::string flipped = good;  // inside the last chunk's ZIP data: zlib's checksum catches it
  flipped[good.size() - 20] = static_cast<char>(flipped[good.size() - 20] ^ 0x10);
  bad.emplace_back("flipped.exr", flipped);

  for (const auto& [name, bytes] : bad) {
    SCOPED_TRACE(name);
    write_all(dir.file(name), bytes);
    EXPECT_INPUT_ERROR_NAMING(read_exr(dir.file(name)), dir.file(name));
  }
  EXPECT_INPUT_ERROR_NAMING(read_png(dir.file("good.exr")), dir.file("good.exr"));
}

TEST(ImageIO, BadSizesFail) {
  TempDir dir;
  const std::string png = dir.file("out.png");
  const std::string exr = dir.file("out.exr");
  const std::vector<std::uint8_t> rgb = gradient(4, 3);
  const std::vector<float> twelve(12, 0.5f), eleven(11, 0.5f);
  const std::array<ExrChannel, 1> ok = {ExrChannel{"Z", twelve}};
  for (const auto& [w, h] : {std::pair{0, 3}, std::pair{4, 0}, std::pair{-4, -3}, std::pair{-1, 1}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    EXPECT_INPUT_ERROR_NAMING(write_png(png, w, h, rgb), png);
    EXPECT_INPUT_ERROR_NAMING(write_exr(exr, w, h, ok), exr);
  }
  EXPECT_INPUT_ERROR_NAMING(write_png(png, 4, 3, std::span(rgb).first(rgb.size() - 1)), png);
  EXPECT_INPUT_ERROR_NAMING(write_png(png, 3, 4, std::span(rgb).first(0)), png);
  const std::array<ExrChannel, 2> short_z = {ExrChannel{"R", twelve}, ExrChannel{"Z", eleven}};
  EXPECT_INPUT_ERROR_NAMING(write_exr(exr, 4, 3, short_z), exr);
  const std::array<ExrChannel, 1> long_z = {ExrChannel{"Z", twelve}};
  EXPECT_INPUT_ERROR_NAMING(write_exr(exr, 3, 3, long_z), exr);
  EXPECT_INPUT_ERROR_NAMING(write_exr(exr, 4, 3, std::span<const ExrChannel>{}), exr);
  EXPECT_TRUE(dir.entries().empty());
}

TEST(ImageIO, BadChannelNamesFail) {
  TempDir dir;
  const std::string exr = dir.file("out.exr");
  const std::vector<float> v(6, 1.0f);
  const std::array<ExrChannel, 2> empty_name = {ExrChannel{"R", v}, ExrChannel{"", v}};
  EXPECT_INPUT_ERROR_NAMING(write_exr(exr, 3, 2, empty_name), exr);
  const std::array<ExrChannel, 3> duplicate = {ExrChannel{"R", v}, ExrChannel{"G", v},
                                               ExrChannel{"R", v}};
  const std::string message = input_error_of([&] { write_exr(exr, 3, 2, duplicate); });
  EXPECT_NE(message.find(exr), std::string::npos) << message;
  EXPECT_NE(message.find("'R'"), std::string::npos) << message;
  // OpenEXR would write these, but read them back under another name (cut at 255 bytes / at NUL).
  const std::array<ExrChannel, 1> longest = {ExrChannel{std::string(255, 'n'), v}};
  write_exr(exr, 3, 2, longest);
  ASSERT_EQ(read_exr(exr).channels.size(), 1u);
  EXPECT_EQ(read_exr(exr).channels[0].first, std::string(255, 'n'));
  std::filesystem::remove(exr);
  const std::array<ExrChannel, 1> too_long = {ExrChannel{std::string(256, 'n'), v}};
  EXPECT_INPUT_ERROR_NAMING(write_exr(exr, 3, 2, too_long), exr);
  const std::array<ExrChannel, 1> nul = {ExrChannel{std::string("Z\0depth", 7), v}};
  EXPECT_INPUT_ERROR_NAMING(write_exr(exr, 3, 2, nul), exr);
  EXPECT_TRUE(dir.entries().empty());
}

TEST(ImageIO, LibpngErrorsBecomeInputErrors) {
  TempDir dir;
  // libpng refuses widths beyond its user limit (1,000,000) from inside png_set_IHDR: the longjmp
  // path. The temporary AtomicFile made before encoding must be gone afterwards.
  const int wide = 1'000'001;
  const std::vector<std::uint8_t> row(std::size_t(wide) * 3, 0);
  const std::string png = dir.file("wide.png");
  const std::string message = input_error_of([&] { write_png(png, wide, 1, row); });
  EXPECT_NE(message.find(png), std::string::npos) << message;
  EXPECT_NE(message.find("IHDR"), std::string::npos) << message;  // libpng's own words survive
  EXPECT_TRUE(dir.entries().empty());
}

// ---------------------------------------------------------------------------------------------
// Atomicity: the old file whole or the new file whole, and never a temporary left behind

TEST(ImageIO, FailedWritesKeepTheOldFile) {
  TempDir dir;
  const std::string old_bytes = "old bytes that must survive";
  const std::string png = dir.file("out.png");
  const std::string exr = dir.file("out.exr");
  write_all(png, old_bytes);
  write_all(exr, old_bytes);

  const std::vector<std::uint8_t> rgb = gradient(4, 4);
  EXPECT_INPUT_ERROR_NAMING(write_png(png, 4, 5, rgb), png);  // wrong buffer size
  const std::vector<std::uint8_t> wide(std::size_t(1'000'001) * 3, 0);
  EXPECT_INPUT_ERROR_NAMING(write_png(png, 1'000'001, 1, wide), png);  // fails inside libpng
  const std::vector<float> sixteen(16, 1.0f), fifteen(15, 1.0f);
  const std::array<ExrChannel, 2> bad_size = {ExrChannel{"R", sixteen}, ExrChannel{"Z", fifteen}};
  EXPECT_INPUT_ERROR_NAMING(write_exr(exr, 4, 4, bad_size), exr);
  const std::array<ExrChannel, 1> long_name = {ExrChannel{std::string(300, 'n'), sixteen}};
  EXPECT_INPUT_ERROR_NAMING(write_exr(exr, 4, 4, long_name), exr);

  EXPECT_EQ(read_all(png), old_bytes);
  EXPECT_EQ(read_all(exr), old_bytes);
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"out.exr", "out.png"}));
}

TEST(ImageIO, SuccessfulWritesReplaceTheOldFileWhole) {
  TempDir dir;
  fs::create_directory(dir.path() / "fresh");
  // Longer than the new files, so that an in-place overwrite would leave a tail behind.
  const std::string old_bytes(200'000, 'o');
  const std::string png = dir.file("out.png");
  const std::string exr = dir.file("out.exr");
  write_all(png, old_bytes);
  write_all(exr, old_bytes);

  const std::vector<std::uint8_t> rgb = gradient(32, 16);
  write_png(png, 32, 16, rgb);
  write_png(dir.file("fresh/out.png"), 32, 16, rgb);
  const RgbzBuffers in = rgbz(8, 8);
  const auto channels = in.channels();
  write_exr(exr, 8, 8, channels);
  write_exr(dir.file("fresh/out.exr"), 8, 8, channels);

  EXPECT_EQ(read_all(png), read_all(dir.file("fresh/out.png")));
  EXPECT_EQ(read_all(exr), read_all(dir.file("fresh/out.exr")));
  EXPECT_EQ(read_png(png).rgb, rgb);
  expect_same_bits(in.z, *read_exr(exr).find("Z"), "Z");
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"fresh", "out.exr", "out.png"}));
  const std::vector<std::string> expected_fresh = {"out.exr", "out.png"};
  std::vector<std::string> fresh;
  for (const auto& entry : fs::directory_iterator(dir.path() / "fresh"))
    fresh.push_back(entry.path().filename());
  std::sort(fresh.begin(), fresh.end());
  EXPECT_EQ(fresh, expected_fresh);
}

}  // namespace
}  // namespace vicinity
