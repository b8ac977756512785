// bench_textures: the texture file's load path (issue 14), for docs/BENCHMARKS.md. Two modes, each
// printing one JSON object per line:
//
//   bench_textures compressions FILE
//     rewrites FILE's rows (any readable version) as version 2 with every compression the writer
//     offers, next to FILE, and reports per compression the bytes, the write time and the best of 3
//     full decodes (read_texture_half_chunks; for zip and zips also by InputFile, the chunk
//     reader's baseline), and, for lossy b44, how many 8-bit texels of the
//     loaded set differ from zip's. FILE itself is decoded too (its own version and layout), as the
//     baseline of the same run. The rewritten files are removed.
//
//   bench_textures rewrite FILE OUT
//     writes FILE's rows (any readable version) as the current version, as `vicinity bake` would.
//
//   bench_textures write-v1 FILE OUT
//     writes FILE's rows in the layout before issue 14 (version 1: FLOAT ao and inside, ZIP, one
//     thread), the baseline the load is compared with in the same run.
//
//   bench_textures load FILE SCENE [--tolerance T] [--cache on|off] [--decoder fastest|openexr] [--storage full|compact|codebook]
//     loads SCENE (not timed), then FILE into a TextureSet through load_textures_for (the path
//     `vicinity render --textures` and the server use; with --decoder openexr the same steps
//     with OpenEXR's InputFile decoding, the baseline of the chunk reader), and reports the wall time, file MB/s,
//     particles/s, the set's resident bytes and the process's peak RSS above its RSS before the
//     load, over those bytes, and whether the set came from its cache (textures/TextureCache.h)
//     or was decoded and the cache written (default --cache off: the file decoded, no cache
//     touched). One load per process: ru_maxrss is per process, which is why run_bench.sh starts
//     one per file.
#include <ImfChannelList.h>
#include <ImfCompression.h>
#include <ImfHeader.h>
#include <ImfFrameBuffer.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "BenchMemory.h"
#include "base/InputError.h"
#include "scene/Crop.h"
#include "scene/Loader.h"
#include "scene/SceneHash.h"
#include "textures/LoadTextures.h"
#include "textures/TextureCache.h"
#include "textures/TextureFile.h"
#include "textures/TextureSet.h"

namespace {

using namespace vicinity;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

using vicinity::bench::current_rss_bytes;
using vicinity::bench::peak_rss_bytes;

const char* name_of(TextureCompression c) {
  switch (c) {
    case TextureCompression::none: return "none";
    case TextureCompression::rle: return "rle";
    case TextureCompression::zips: return "zips";
    case TextureCompression::zip: return "zip";
    case TextureCompression::piz: return "piz";
    case TextureCompression::b44: return "b44";
  }
  return "?";
}

// Best of 3 full decodes as half rows (the load path's read); a checksum keeps the reads honest.
double decode_seconds(const std::string& path, std::uint64_t& checksum, TextureDecoder decoder = TextureDecoder::kFastest) {
  double best = 1e30;
  for (int i = 0; i < 3; ++i) {
    checksum = 0;
    const auto t0 = Clock::now();
    read_texture_half_chunks(
        path, 4096, [&](const TextureHalfRows& rows) {
          for (std::size_t k = 0; k < rows.ao.size(); k += 61) checksum += rows.ao[k];
        },
        decoder);
    best = std::min(best, since(t0));
  }
  return best;
}

TextureSet set_of(const std::string& path, int tolerance) {
  const TextureFileInfo info = read_texture_info(path);
  TextureSet::Builder builder(info.resolution, info.particles, info.gamma, info.ao_max, tolerance);
  if (info.light) builder.enable_light(info.light->max);
  read_texture_half_chunks(path, 4096, [&](const TextureHalfRows& rows) { builder.add_half_rows(rows.ao, rows.light); });
  return std::move(builder).finish();
}

int compressions(const std::string& path) {
  const TextureFileInfo info = read_texture_info(path);
  const double particles = static_cast<double>(info.particles);
  std::uint64_t checksum = 0;
  {
    const double s = decode_seconds(path, checksum);
    const double mb = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
    std::printf("{\"file\": \"%s\", \"version\": %d, \"particles\": %.0f, \"mb\": %.2f, \"bytes_per_particle\": %.1f, "
                "\"decode_s\": %.3f, \"decode_mb_per_s\": %.1f}\n",
                path.c_str(), info.format_version, particles, mb, mb * 1e6 / particles, s, mb / s);
  }
  const int res = info.resolution;
  std::vector<std::uint8_t> reference;  // zip's set at full resolution, for b44's error
  for (TextureCompression c : {TextureCompression::none, TextureCompression::rle, TextureCompression::zips,
                               TextureCompression::zip, TextureCompression::piz, TextureCompression::b44}) {
    const std::string out = path + "." + name_of(c) + ".exr";
    const auto t0 = Clock::now();
    {
      TextureFileWriter writer(out, info, c);
      read_texture_chunks(path, 4096, [&](const TextureRows& rows) { writer.append(rows.ao, rows.inside, rows.light); });
      writer.commit();
    }
    const double write_s = since(t0);
    const double mb = static_cast<double>(std::filesystem::file_size(out)) / 1e6;
    const double s = decode_seconds(out, checksum);
    const bool chunk_reader = c == TextureCompression::zip || c == TextureCompression::zips;
    const double openexr_s = chunk_reader ? decode_seconds(out, checksum, TextureDecoder::kOpenExr) : s;
    // 8-bit texels at full resolution, as the renderer would sample them at texel centres.
    const TextureSet set = set_of(out, -1);
    std::vector<std::uint8_t> texels;
    texels.reserve(set.size() * static_cast<std::size_t>(res * res));
    for (std::size_t p = 0; p < set.size(); ++p)
      for (int j = 0; j < res; ++j)
        for (int i = 0; i < res; ++i)
          texels.push_back(static_cast<std::uint8_t>(
              set.lookup(p, (static_cast<float>(i) + 0.5f) / static_cast<float>(res), (static_cast<float>(j) + 0.5f) / static_cast<float>(res)) * 255.f + 0.5f));
    std::size_t differ = 0;
    int worst = 0;
    if (c == TextureCompression::zip) reference = texels;
    if (!reference.empty())
      for (std::size_t k = 0; k < texels.size(); ++k) {
        const int d = std::abs(int(texels[k]) - int(reference[k]));
        differ += d != 0;
        worst = std::max(worst, d);
      }
    std::printf("{\"compression\": \"%s\", \"mb\": %.2f, \"bytes_per_particle\": %.1f, \"write_s\": %.2f, \"decode_s\": %.3f, "
                "\"decode_openexr_s\": %.3f, \"decode_mb_per_s\": %.1f, \"decoded_mb_per_s\": %.1f, \"particles_per_s\": %.0f, "
                "\"texels_differing_from_zip\": %zu, \"max_steps_from_zip\": %d}\n",
                name_of(c), mb, mb * 1e6 / particles, write_s, s, openexr_s, mb / s, particles * res * res * 2 / 1e6 / s, particles / s,
                reference.empty() ? std::size_t{0} : differ, worst);
    std::filesystem::remove(out);
  }
  return checksum == 0xffffffffffffffffull ? 1 : 0;  // never: keeps the decodes from being optimised away
}

int rewrite(const std::string& path, const std::string& out_path) {
  TextureFileWriter writer(out_path, read_texture_info(path));
  read_texture_chunks(path, 4096, [&](const TextureRows& rows) { writer.append(rows.ao, rows.inside, rows.light); });
  writer.commit();
  return 0;
}

int write_v1(const std::string& path, const std::string& out_path) {
  const TextureFileInfo info = read_texture_info(path);
  Imf::Header header = Imf::InputFile(path.c_str()).header();
  header.compression() = Imf::ZIP_COMPRESSION;
  header.channels() = Imf::ChannelList();
  header.channels().insert("ao", Imf::Channel(Imf::FLOAT));
  header.channels().insert("inside", Imf::Channel(Imf::FLOAT));
  if (info.light) header.channels().insert("light", Imf::Channel(Imf::FLOAT));
  header.insert("vicinity.format", Imf::StringAttribute("vicinity-textures 1"));
  Imf::OutputFile out(out_path.c_str(), header, 1);
  const int width = static_cast<int>(info.texels_per_row());
  std::vector<float> inside;
  read_texture_chunks(path, 4096, [&](const TextureRows& rows) {
    inside.assign(rows.inside.begin(), rows.inside.end());  // 0/1 as floats
    const Imath::V2i origin(0, static_cast<int>(rows.first_row));
    const std::size_t row_bytes = static_cast<std::size_t>(width) * sizeof(float);
    Imf::FrameBuffer frame;
    frame.insert("ao", Imf::Slice::Make(Imf::FLOAT, rows.ao.data(), origin, width, std::int64_t(rows.count), sizeof(float), row_bytes));
    frame.insert("inside", Imf::Slice::Make(Imf::FLOAT, inside.data(), origin, width, std::int64_t(rows.count), sizeof(float), row_bytes));
    if (info.light)
      frame.insert("light", Imf::Slice::Make(Imf::FLOAT, rows.light.data(), origin, width, std::int64_t(rows.count), sizeof(float), row_bytes));
    out.setFrameBuffer(frame);
    out.writePixels(static_cast<int>(rows.count));
  });
  return 0;
}

// load_textures_for without a cache, its file decoded by InputFile: the chunk reader's baseline.
TextureSet load_by_openexr(const std::string& path, const Scene& scene, const Crop& crop, std::size_t particles, int tolerance,
                           TextureStorage storage) {
  const TextureFileInfo info = read_texture_info(path);
  check_texture_match(path, info, geometry_hash(scene), describe(crop), particles);
  TextureSet::Builder builder(info.resolution, particles, info.gamma, info.ao_max, tolerance, storage);
  builder.set_bake_samples(info.samples);
  if (info.light) builder.enable_light(info.light->max);
  read_texture_half_chunks(
      path, 4096, [&](const TextureHalfRows& rows) { builder.add_half_rows(rows.ao, rows.light); }, TextureDecoder::kOpenExr);
  return std::move(builder).finish();
}

int load(const std::string& path, const std::string& scene_path, int tolerance, TextureCaching caching, TextureDecoder decoder,
         TextureStorage storage) {
  const Scene scene = load_scene(scene_path);
  const Crop crop;  // the whole scene
  const std::size_t particles = select(scene, crop).size();
  const std::size_t rss_before = current_rss_bytes();
  const auto t0 = Clock::now();
  TextureLoadReport report;
  const TextureSet set = decoder == TextureDecoder::kOpenExr
                             ? load_by_openexr(path, scene, crop, particles, tolerance, storage)
                             : load_textures_for(path, scene, crop, particles, tolerance, storage, caching, &report);
  const double s = since(t0);
  const std::filesystem::path cache = texture_cache_path(path, tolerance, storage);
  const double cache_mb = std::filesystem::exists(cache) ? static_cast<double>(std::filesystem::file_size(cache)) / 1e6 : 0.0;
  const std::size_t peak = peak_rss_bytes();
  const double mb = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  const double resident = static_cast<double>(set.memory_bytes());
  std::printf("{\"file\": \"%s\", \"decoder\": \"%s\", \"storage\": \"%s\", \"codewords\": %zu, \"version\": %d, \"tolerance\": %d, \"particles\": %zu, \"mb\": %.2f, \"load_s\": %.3f, "
              "\"file_mb_per_s\": %.1f, \"particles_per_s\": %.0f, \"resident_mb\": %.2f, \"peak_above_before_mb\": %.2f, "
              "\"peak_over_resident\": %.3f, \"levels_1_reduced_full\": [%zu, %zu, %zu], \"cache\": \"%s\", \"cache_mb\": %.2f}\n",
              path.c_str(), decoder == TextureDecoder::kOpenExr ? "openexr" : "fastest", to_string(storage), set.level_counts().codeword,
              read_texture_info(path).format_version, tolerance, particles, mb, s, mb / s,
              static_cast<double>(particles) / s, resident / 1e6, static_cast<double>(peak - rss_before) / 1e6,
              static_cast<double>(peak - rss_before) / resident, set.level_counts().one, set.level_counts().reduced,
              set.level_counts().full,
              caching == TextureCaching::kOff ? "off" : report.from_cache ? "read" : report.cache_written ? "written" : "unwritable",
              cache_mb);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc >= 3 && std::strcmp(argv[1], "compressions") == 0) return compressions(argv[2]);
    if (argc >= 4 && std::strcmp(argv[1], "write-v1") == 0) return write_v1(argv[2], argv[3]);
    if (argc >= 4 && std::strcmp(argv[1], "rewrite") == 0) return rewrite(argv[2], argv[3]);
    if (argc >= 4 && std::strcmp(argv[1], "load") == 0) {
      int tolerance = kDefaultTextureTolerance;
      TextureCaching caching = TextureCaching::kOff;
      TextureDecoder decoder = TextureDecoder::kFastest;
      TextureStorage storage = kDefaultTextureStorage;
      for (int i = 4; i + 1 < argc; i += 2) {
        if (std::strcmp(argv[i], "--tolerance") == 0) tolerance = std::atoi(argv[i + 1]);
        else if (std::strcmp(argv[i], "--cache") == 0) caching = std::strcmp(argv[i + 1], "on") == 0 ? TextureCaching::kOn : TextureCaching::kOff;
        else if (std::strcmp(argv[i], "--decoder") == 0) decoder = std::strcmp(argv[i + 1], "openexr") == 0 ? TextureDecoder::kOpenExr : TextureDecoder::kFastest;
        else if (std::strcmp(argv[i], "--storage") == 0) storage = texture_storage_from_name(argv[i + 1]).value_or(kDefaultTextureStorage);
      }
      if (decoder == TextureDecoder::kOpenExr && caching == TextureCaching::kOn) {
        std::fprintf(stderr, "bench_textures: --decoder openexr measures decoding: it reads no cache\n");
        return 2;
      }
      return load(argv[2], argv[3], tolerance, caching, decoder, storage);
    }
  } catch (const InputError& e) {
    std::fprintf(stderr, "bench_textures: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "usage: bench_textures compressions FILE | rewrite FILE OUT | write-v1 FILE OUT | load FILE SCENE [--tolerance T] [--cache on|off] [--decoder fastest|openexr] [--storage full|compact|codebook]\n");
  return 2;
}
