// Png: write_png and read_png on top of libpng 1.6. libpng reports errors by longjmp; this file
// confines every setjmp to one small function per phase whose frame (and every frame a longjmp can
// skip) holds only trivially destructible objects, and turns the recorded message into an
// InputError after that function has returned. No C++ exception ever unwinds through libpng.
#include <png.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include "base/AtomicFile.h"
#include "base/InputError.h"
#include "imageio/FileBytes.h"
#include "imageio/ImageIO.h"

namespace vicinity {

namespace {

constexpr std::size_t kMessageSize = 256;

// What libpng's callbacks share with us (through png's error and io pointers). Plain data only:
// a longjmp may leave the callbacks at any point.
struct PngContext {
  std::vector<std::uint8_t>* out = nullptr;  // writing: the encoded file grows here
  const std::uint8_t* in = nullptr;          // reading: the whole file, already in memory
  std::size_t in_size = 0;
  std::size_t in_pos = 0;
  char error[kMessageSize] = {};
  char warning[kMessageSize] = {};  // the last one; it often says why the error that follows came
};

void copy_message(char (&to)[kMessageSize], png_const_charp message) {
  std::snprintf(to, kMessageSize, "%s", message ? message : "unknown error");
}

PngContext& context_of_error(png_structp png) { return *static_cast<PngContext*>(png_get_error_ptr(png)); }
PngContext& context_of_io(png_structp png) { return *static_cast<PngContext*>(png_get_io_ptr(png)); }

// Must not return: libpng would then print the message to stderr and longjmp itself.
[[noreturn]] void on_png_error(png_structp png, png_const_charp message) {
  copy_message(context_of_error(png).error, message);
  png_longjmp(png, 1);
}

// Recorded rather than printed: a server's stderr is no place for libpng's chatter, and a warning
// that matters (e.g. "Image width exceeds user limit") is reported with the error it leads to.
void on_png_warning(png_structp png, png_const_charp message) {
  copy_message(context_of_error(png).warning, message);
}

void on_png_write(png_structp png, png_bytep data, png_size_t size) {
  bool ok = true;
  try {
    std::vector<std::uint8_t>& out = *context_of_io(png).out;
    out.insert(out.end(), data, data + size);
  } catch (const std::bad_alloc&) {
    ok = false;  // must not unwind through libpng; report it the libpng way, outside the try
  }
  if (!ok) png_error(png, "out of memory while encoding");
}

void on_png_flush(png_structp) {}  // the bytes go to memory; AtomicFile does the real flushing

void on_png_read(png_structp png, png_bytep data, png_size_t size) {
  PngContext& ctx = context_of_io(png);
  if (size > ctx.in_size - ctx.in_pos) png_error(png, "unexpected end of file");
  std::memcpy(data, ctx.in + ctx.in_pos, size);
  ctx.in_pos += size;
}

std::string failure_text(const PngContext& ctx) {
  std::string text = ctx.error;
  if (ctx.warning[0] != '\0') text += std::string(" (after warning: ") + ctx.warning + ")";
  return text;
}

// RAII for libpng's write handles.
class PngWriteHandles {
 public:
  explicit PngWriteHandles(PngContext& ctx)
      : png_(png_create_write_struct(PNG_LIBPNG_VER_STRING, &ctx, on_png_error, on_png_warning)),
        info_(png_ ? png_create_info_struct(png_) : nullptr) {}
  ~PngWriteHandles() { png_destroy_write_struct(&png_, &info_); }  // accepts null handles
  PngWriteHandles(const PngWriteHandles&) = delete;
  PngWriteHandles& operator=(const PngWriteHandles&) = delete;

  bool ok() const { return png_ && info_; }
  png_structp png() const { return png_; }
  png_infop info() const { return info_; }

 private:
  png_structp png_;
  png_infop info_;
};

// RAII for libpng's read handles.
class PngReadHandles {
 public:
  explicit PngReadHandles(PngContext& ctx)
      : png_(png_create_read_struct(PNG_LIBPNG_VER_STRING, &ctx, on_png_error, on_png_warning)),
        info_(png_ ? png_create_info_struct(png_) : nullptr) {}
  ~PngReadHandles() { png_destroy_read_struct(&png_, &info_, nullptr); }
  PngReadHandles(const PngReadHandles&) = delete;
  PngReadHandles& operator=(const PngReadHandles&) = delete;

  bool ok() const { return png_ && info_; }
  png_structp png() const { return png_; }
  png_infop info() const { return info_; }

 private:
  png_structp png_;
  png_infop info_;
};

// The libpng calls of each phase. They run below a setjmp and hold only trivially destructible
// locals, so a longjmp out of them skips nothing that needs destroying.
void encode_steps(png_structp png, png_infop info, int width, int height, const std::uint8_t* rgb) {
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  // sRGB plus the matching gAMA/cHRM, so that viewers that ignore sRGB still show the right colours.
  png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(png, info);
  const std::size_t stride = static_cast<std::size_t>(width) * 3;
  for (int y = 0; y < height; ++y) png_write_row(png, rgb + static_cast<std::size_t>(y) * stride);
  png_write_end(png, nullptr);
}

struct PngLayout {  // what the header phase tells the row phase
  png_uint_32 width = 0, height = 0;
  int passes = 1;
  std::size_t row_bytes = 0;
  int channels = 0, bit_depth = 0;
};

void read_header_steps(png_structp png, png_infop info, PngLayout* layout) {
  png_read_info(png, info);
  const int color = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (depth == 16) png_set_scale_16(png);  // rounds, where png_set_strip_16 truncates
  if ((color & PNG_COLOR_MASK_COLOR) == 0) png_set_gray_to_rgb(png);
  // Unconditional: an alpha channel can also come from a palette's tRNS (png_set_palette_to_rgb
  // expands it); libpng does nothing when the rows end up without alpha.
  png_set_strip_alpha(png);
  layout->passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  layout->width = png_get_image_width(png, info);
  layout->height = png_get_image_height(png, info);
  layout->row_bytes = png_get_rowbytes(png, info);
  layout->channels = png_get_channels(png, info);
  layout->bit_depth = png_get_bit_depth(png, info);
}

void read_rows_steps(png_structp png, const PngLayout* layout, std::uint8_t* rgb) {
  // Interlaced files need every row visited once per pass; libpng merges each pass into the row.
  for (int pass = 0; pass < layout->passes; ++pass)
    for (png_uint_32 y = 0; y < layout->height; ++y)
      png_read_row(png, rgb + static_cast<std::size_t>(y) * layout->row_bytes, nullptr);
  png_read_end(png, nullptr);  // reads up to IEND, so a truncated or corrupt tail is an error too
}

// The setjmp points: true on success, false with the message in the PngContext.
bool encode_guarded(png_structp png, png_infop info, int width, int height, const std::uint8_t* rgb) {
  if (setjmp(png_jmpbuf(png))) return false;
  encode_steps(png, info, width, height, rgb);
  return true;
}

bool read_header_guarded(png_structp png, png_infop info, PngLayout* layout) {
  if (setjmp(png_jmpbuf(png))) return false;
  read_header_steps(png, info, layout);
  return true;
}

bool read_rows_guarded(png_structp png, const PngLayout* layout, std::uint8_t* rgb) {
  if (setjmp(png_jmpbuf(png))) return false;
  read_rows_steps(png, layout, rgb);
  return true;
}

void write_png_unguarded(const std::string& path, int width, int height,
                         std::span<const std::uint8_t> rgb) {
  if (width <= 0 || height <= 0)
    throw InputError(path + ": image size must be positive, got " + std::to_string(width) + "x" +
                     std::to_string(height));
  const std::uint64_t expected = std::uint64_t(width) * std::uint64_t(height) * 3;
  if (rgb.size() != expected)
    throw InputError(path + ": RGB buffer has " + std::to_string(rgb.size()) + " bytes, expected " +
                     std::to_string(width) + "x" + std::to_string(height) + "x3 = " +
                     std::to_string(expected));

  // Opened first so that an unwritable directory fails before the encoding work; if anything
  // below throws, the AtomicFile's destructor removes the temporary and the old file stays.
  AtomicFile file(path);

  std::vector<std::uint8_t> encoded;
  encoded.reserve(static_cast<std::size_t>(expected / 2 + 1024));
  PngContext ctx;
  ctx.out = &encoded;
  PngWriteHandles handles(ctx);
  if (!handles.ok()) throw InputError(path + ": cannot initialise libpng");
  png_set_write_fn(handles.png(), &ctx, on_png_write, on_png_flush);
  if (!encode_guarded(handles.png(), handles.info(), width, height, rgb.data()))
    throw InputError(path + ": cannot encode PNG: " + failure_text(ctx));

  file.write(encoded.data(), encoded.size());
  file.commit();
}

Rgb8Image read_png_unguarded(const std::string& path) {
  const std::vector<std::uint8_t> bytes = imageio_detail::read_file_bytes(path);
  constexpr std::size_t kSignatureSize = 8;
  if (bytes.size() < kSignatureSize || png_sig_cmp(bytes.data(), 0, kSignatureSize) != 0)
    throw InputError(path + ": not a PNG file (bad signature)");

  PngContext ctx;
  ctx.in = bytes.data();
  ctx.in_size = bytes.size();
  PngReadHandles handles(ctx);
  if (!handles.ok()) throw InputError(path + ": cannot initialise libpng");
  png_set_read_fn(handles.png(), &ctx, on_png_read);

  PngLayout layout;
  if (!read_header_guarded(handles.png(), handles.info(), &layout))
    throw InputError(path + ": invalid PNG file: " + failure_text(ctx));
  if (layout.channels != 3 || layout.bit_depth != 8 ||
      layout.row_bytes != std::size_t(layout.width) * 3)
    throw InputError(path + ": PNG layout cannot be converted to RGB8");
  if (std::uint64_t(layout.width) * layout.height > kMaxImagePixels)
    throw InputError(path + ": PNG image of " + std::to_string(layout.width) + "x" +
                     std::to_string(layout.height) + " pixels is larger than supported");

  // Allocated here, between the two guarded phases: no longjmp can cross this frame's vector.
  Rgb8Image image;
  image.width = static_cast<int>(layout.width);
  image.height = static_cast<int>(layout.height);
  image.rgb.resize(layout.row_bytes * layout.height);
  if (!read_rows_guarded(handles.png(), &layout, image.rgb.data()))
    throw InputError(path + ": invalid PNG file: " + failure_text(ctx));
  return image;
}

}  // namespace

void write_png(const std::string& path, int width, int height, std::span<const std::uint8_t> rgb) {
  try {
    write_png_unguarded(path, width, height, rgb);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {  // e.g. std::bad_alloc: still reported as this file's failure
    throw InputError(path + ": cannot write PNG: " + e.what());
  } catch (...) {
    throw InputError(path + ": cannot write PNG: unknown error");
  }
}

Rgb8Image read_png(const std::string& path) {
  try {
    return read_png_unguarded(path);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path + ": cannot read PNG: " + e.what());
  } catch (...) {
    throw InputError(path + ": cannot read PNG: unknown error");
  }
}

}  // namespace vicinity
