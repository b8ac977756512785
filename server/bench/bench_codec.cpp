// bench_codec: what a 1280x720 frame of vicinity's own renderer costs on the wire. Renders the
// demo scene (200k fireball, cut away as `make run` does, colour-mapped temperature, shadows)
// and 1M random spheres, then measures on one thread, best of N: every row filter x zstd level
// 1 and 3 against PNG (libpng in memory, default and fastest zlib level) as the reference, JPEG
// qualities, reduced-resolution renders upscaled bilinearly (what the client does with them),
// each lossy setting's PSNR and max error against the lossless full frame, and the edge mask.
// Prints Markdown for docs/BENCHMARKS.md. Usage: bench_codec [--repeat N] [--random N] [--fireball N]
#include <png.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "codec/JpegCodec.h"
#include "codec/RowFilter.h"
#include "codec/ZstdCodec.h"
#include "render/Renderer.h"
#include "scene/Crop.h"
#include "scene/Generators.h"

namespace vicinity {
namespace {

using Clock = std::chrono::steady_clock;
using Bytes = std::vector<std::uint8_t>;

template <typename F>
double best_ms(int repeat, F&& f) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < repeat; ++i) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  return best;
}

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "bench_codec: %s\n", what);
  std::exit(1);
}

// --- PNG in memory (the reference). Errors abort the benchmark, so no longjmp needs to unwind.
[[noreturn]] void on_png_error(png_structp, png_const_charp message) { fail(message); }
void on_png_warning(png_structp, png_const_charp) {}
void on_png_write(png_structp png, png_bytep data, png_size_t size) {
  Bytes& out = *static_cast<Bytes*>(png_get_io_ptr(png));
  out.insert(out.end(), data, data + size);
}
void on_png_flush(png_structp) {}

void encode_png(const Bytes& rgb, int w, int h, int zlib_level, Bytes& out) {
  out.clear();
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, on_png_error, on_png_warning);
  png_infop info = png_create_info_struct(png);
  png_set_write_fn(png, &out, on_png_write, on_png_flush);
  png_set_compression_level(png, zlib_level);
  png_set_IHDR(png, info, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < h; ++y) png_write_row(png, rgb.data() + std::size_t(y) * w * 3);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
}

Bytes decode_png(const Bytes& bytes) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, bytes.data(), bytes.size())) fail(image.message);
  image.format = PNG_FORMAT_RGB;
  Bytes rgb(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr)) fail(image.message);
  return rgb;
}

// Bilinear upscale by an integer factor with pixel centres aligned (as a browser's smoothed
// drawImage does): source coordinate (x + 0.5) / factor - 0.5, clamped at the borders.
void upscale_bilinear(const Bytes& src, int sw, int sh, int w, int h, Bytes& out) {
  out.resize(std::size_t(w) * h * 3);
  const double fx = double(sw) / w, fy = double(sh) / h;
  std::vector<int> x0(static_cast<std::size_t>(w)), x1(static_cast<std::size_t>(w));
  std::vector<float> wx(static_cast<std::size_t>(w));
  for (int x = 0; x < w; ++x) {
    const double s = std::clamp((x + 0.5) * fx - 0.5, 0.0, double(sw - 1));
    x0[x] = static_cast<int>(s);
    x1[x] = std::min(x0[x] + 1, sw - 1);
    wx[x] = static_cast<float>(s - x0[x]);
  }
  for (int y = 0; y < h; ++y) {
    const double s = std::clamp((y + 0.5) * fy - 0.5, 0.0, double(sh - 1));
    const int y0 = static_cast<int>(s), y1 = std::min(y0 + 1, sh - 1);
    const float wy = static_cast<float>(s - y0);
    const std::uint8_t* r0 = src.data() + std::size_t(y0) * sw * 3;
    const std::uint8_t* r1 = src.data() + std::size_t(y1) * sw * 3;
    std::uint8_t* o = out.data() + std::size_t(y) * w * 3;
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        const float top = r0[x0[x] * 3 + c] + wx[x] * (r0[x1[x] * 3 + c] - r0[x0[x] * 3 + c]);
        const float bottom = r1[x0[x] * 3 + c] + wx[x] * (r1[x1[x] * 3 + c] - r1[x0[x] * 3 + c]);
        o[x * 3 + c] = static_cast<std::uint8_t>(top + wy * (bottom - top) + 0.5f);
      }
  }
}

struct Error {
  double psnr, max_abs;
};
Error compare(const Bytes& reference, const Bytes& other) {
  double se = 0;
  int worst = 0;
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const int d = std::abs(int(reference[i]) - int(other[i]));
    se += double(d) * d;
    worst = std::max(worst, d);
  }
  const double mse = se / static_cast<double>(reference.size());
  return {mse == 0 ? std::numeric_limits<double>::infinity() : 10 * std::log10(255.0 * 255.0 / mse), double(worst)};
}

struct Rendered {
  Frame frame;
  double render_ms;
};

struct Lossless {
  std::string name;
  std::size_t bytes;
  double encode_ms, decode_ms;
};

void bench_frame(const char* label, const Scene& scene, const Crop& crop, const RenderSettings& base, int repeat) {
  EmbreeDevice device;
  const SphereBvh bvh(device, scene, select(scene, crop));
  const CameraParams camera = CameraParams::framing(scene.bounds(), double(base.width) / base.height);
  Renderer renderer;
  std::vector<Rendered> frames;  // reduce 1, 2, 4
  for (const int reduce : {1, 2, 4}) {
    RenderSettings s = base;
    s.reduce = reduce;
    s.edges.enabled = base.edges.enabled && reduce == 1;
    Rendered r{renderer.render(bvh, camera, s), 0};
    r.render_ms = r.frame.timings.total_ms;
    for (int i = 1; i < 3; ++i) r.render_ms = std::min(r.render_ms, renderer.render(bvh, camera, s).timings.total_ms);
    frames.push_back(std::move(r));
  }
  const Frame& full = frames[0].frame;
  const int w = full.width, h = full.height;
  const double raw = double(full.rgb.size());
  std::printf("\n### %s: %dx%d, %zu spheres, raw RGB %.0f bytes\n\n", label, w, h, bvh.size(), raw);

  // Lossless: every filter x level, then PNG.
  std::vector<Lossless> rows;
  Bytes scratch(full.rgb.size());
  for (const int level : {1, 3}) {
    ZstdEncoder encoder(level);
    ZstdDecoder decoder;
    for (const RowFilter f : kAllRowFilters) {
      Bytes payload;
      const double enc = best_ms(repeat, [&] {
        const auto p = encoder.encode_rgb(full.rgb, w, h, f);
        payload.assign(p.begin(), p.end());
      });
      Bytes back;
      const double dec = best_ms(repeat, [&] { back = decoder.decode_rgb(payload, w, h, f); });
      if (back != full.rgb) fail("zstd round trip is not exact");
      rows.push_back({"zstd " + std::to_string(level) + ", " + std::string(row_filter_name(f)) +
                          (f == kDefaultFrameFilter && level == 1 ? " (default)" : ""),
                      payload.size(), enc, dec});
    }
  }
  std::vector<double> filter_ms;
  for (const RowFilter f : kAllRowFilters)
    filter_ms.push_back(best_ms(repeat, [&] { apply_filter(f, full.rgb, w, h, scratch); }));
  const std::size_t zstd_rows = rows.size();
  for (const auto& [name, level] : {std::pair{"PNG, zlib 6 (libpng default), adaptive filters", 6},
                                    std::pair{"PNG, zlib 1 (fastest), adaptive filters", 1}}) {
    Bytes png;
    const double enc = best_ms(repeat, [&] { encode_png(full.rgb, w, h, level, png); });
    Bytes back;
    const double dec = best_ms(repeat, [&] { back = decode_png(png); });
    if (back != full.rgb) fail("PNG round trip is not exact");
    rows.push_back({name, png.size(), enc, dec});
  }
  const Lossless& png6 = rows[zstd_rows];
  const Lossless& chosen = rows[static_cast<std::size_t>(kDefaultFrameFilter)];  // level 1 rows come first
  std::string meeting;
  for (std::size_t i = 0; i < zstd_rows; ++i)
    if (rows[i].bytes <= png6.bytes && rows[i].encode_ms * 10 <= png6.encode_ms && rows[i].encode_ms < 5)
      meeting += (meeting.empty() ? "" : ", ") + rows[i].name;
  const bool small = chosen.bytes <= png6.bytes, fast = chosen.encode_ms * 10 <= png6.encode_ms;
  std::printf("Lossless, one thread, best of %d. Targets for the default (%s): "
              "no larger than PNG (default): %.2fx, %s; >= 10x PNG's encode speed: %.1fx, %s; "
              "encode < 5 ms per frame per core: %.2f ms, %s. "
              "Settings meeting all three: %s.\n\n",
              repeat, chosen.name.c_str(), double(chosen.bytes) / double(png6.bytes), small ? "met" : "NOT met",
              png6.encode_ms / chosen.encode_ms, fast ? "met" : "NOT met", chosen.encode_ms,
              chosen.encode_ms < 5 ? "met" : "NOT met", meeting.empty() ? "none" : meeting.c_str());
  std::printf("| codec | bytes/frame | ratio | vs PNG default | encode ms | decode ms "
              "| encode speed vs PNG default |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const Lossless& r : rows)
    std::printf("| %s | %zu | %.1f | %.2fx | %.2f | %.2f | %.1fx |\n", r.name.c_str(), r.bytes, raw / double(r.bytes),
                double(r.bytes) / double(png6.bytes), r.encode_ms, r.decode_ms, png6.encode_ms / r.encode_ms);
  std::printf("\nFilter alone (apply_filter, ms):");
  for (std::size_t i = 0; i < filter_ms.size(); ++i)
    std::printf(" %s %.2f%s", std::string(row_filter_name(kAllRowFilters[i])).c_str(), filter_ms[i],
                i + 1 < filter_ms.size() ? "," : "\n");

  // Lossy and reduced resolution against the lossless full frame.
  std::printf("\nLossy / reduced resolution against the lossless full frame (PSNR over RGB bytes; reduced renders "
              "upscaled bilinearly to %dx%d, as the client shows them):\n\n", w, h);
  std::printf("| render | codec | render ms (2 threads) | bytes/frame | vs lossless default | encode ms | decode ms "
              "| upscale ms | PSNR dB | max abs err |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  ZstdEncoder zstd;
  ZstdDecoder unzstd;
  JpegEncoder jpeg;
  JpegDecoder unjpeg;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const Frame& f = frames[k].frame;
    const int reduce = 1 << k;
    for (const int quality : {0, 50, 75, 85, 95}) {
      if (quality == 0 && reduce == 1) continue;  // that is the lossless table
      Bytes payload, decoded, up;
      double enc = 0, dec = 0, upscale = 0;
      if (quality == 0) {
        enc = best_ms(repeat, [&] {
          const auto p = zstd.encode_rgb(f.rgb, f.width, f.height, kDefaultFrameFilter);
          payload.assign(p.begin(), p.end());
        });
        dec = best_ms(repeat, [&] { decoded = unzstd.decode_rgb(payload, f.width, f.height, kDefaultFrameFilter); });
      } else {
        enc = best_ms(repeat, [&] {
          const auto p = jpeg.encode(f.rgb, f.width, f.height, quality);
          payload.assign(p.begin(), p.end());
        });
        int dw = 0, dh = 0;
        dec = best_ms(repeat, [&] { decoded = unjpeg.decode(payload, dw, dh); });
      }
      const Bytes* shown = &decoded;
      if (reduce > 1) {
        upscale = best_ms(repeat, [&] { upscale_bilinear(decoded, f.width, f.height, w, h, up); });
        shown = &up;
      }
      const Error e = compare(full.rgb, *shown);
      const std::string codec = quality == 0 ? "zstd 1, " + std::string(row_filter_name(kDefaultFrameFilter))
                                             : "JPEG q" + std::to_string(quality);
      std::printf("| %dx%d (reduce %d) | %s | %.1f | %zu | %.2fx | %.2f | %.2f | %s | %.1f | %.0f |\n", f.width,
                  f.height, reduce, codec.c_str(), frames[k].render_ms, payload.size(),
                  double(payload.size()) / double(chosen.bytes), enc, dec,
                  reduce > 1 ? std::to_string(upscale).substr(0, 4).c_str() : "-", e.psnr, e.max_abs);
    }
  }

  if (!full.edges.empty()) {
    std::size_t covered = 0;
    for (const std::uint8_t v : full.edges) covered += v != 0;
    std::printf("\nEdge overlay (%dx%d coverage bytes, %.1f%% of pixels non-zero):\n\n", w, h,
                100.0 * double(covered) / double(full.edges.size()));
    std::printf("| codec | bytes/frame | ratio | encode ms | decode ms |\n|---|---|---|---|---|\n");
    for (const int level : {1, 3}) {
      ZstdEncoder encoder(level);
      ZstdDecoder decoder;
      Bytes payload, back;
      const double enc = best_ms(repeat, [&] {
        const auto p = encoder.encode_mask(full.edges);
        payload.assign(p.begin(), p.end());
      });
      const double dec = best_ms(repeat, [&] { back = decoder.decode_mask(payload, full.edges.size()); });
      if (back != full.edges) fail("mask round trip is not exact");
      std::printf("| zstd %d | %zu | %.1f | %.2f | %.2f |\n", level, payload.size(),
                  double(full.edges.size()) / double(payload.size()), enc, dec);
    }
  }
  std::fflush(stdout);
}

}  // namespace
}  // namespace vicinity

int main(int argc, char** argv) {
  using namespace vicinity;
  int repeat = 7;
  std::uint64_t random_n = 1000000, fireball_n = 200000;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--repeat") == 0) repeat = std::max(1, std::atoi(argv[i + 1]));
    if (std::strcmp(argv[i], "--random") == 0) random_n = std::strtoull(argv[i + 1], nullptr, 10);
    if (std::strcmp(argv[i], "--fireball") == 0) fireball_n = std::strtoull(argv[i + 1], nullptr, 10);
  }
  RenderSettings s;
  s.width = 1280;
  s.height = 720;
  s.shading.shadows = true;
  s.edges.enabled = true;

  // The demo (Makefile `run`): the fireball cut at z = 0.1, coolwarm log temperature, ambient 0.5,
  // shadows, edges at 4 mean radii. (Without the baked textures `make run` adds: see BENCHMARKS.md.)
  GeneratorParams fireball;
  fireball.count = fireball_n;
  const Scene ball = generate(GeneratorKind::Fireball, fireball);
  RenderSettings demo = s;
  demo.shading.attribute = "temperature";
  demo.shading.mapping.kind = ColorMapKind::Coolwarm;
  demo.shading.mapping.log_scale = true;
  demo.shading.ambient = 0.5f;
  demo.edges.threshold = 4.f;
  Crop cut;
  cut.box = Bounds3d({-1, -1, -1}, {1, 1, 0.1});
  bench_frame("demo: fireball (gen fireball -n 200000), --crop-box -1,-1,-1,1,1,0.1, coolwarm log temperature, shadows",
              ball, cut, demo, repeat);

  GeneratorParams random;
  random.count = random_n;
  const Scene cube = generate(GeneratorKind::Random, random);
  RenderSettings plain = s;
  plain.shading.attribute = cube.attributes().front().name;
  plain.edges.threshold = 1.f;
  bench_frame("random (gen random -n 1000000), viridis, shadows", cube, {}, plain, repeat);
  return 0;
}
