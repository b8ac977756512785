// bench_stand_ins: what approximate reuse (serve --live-ao-reuse-beyond R, live/Reuse.h) buys
// after a crop change with unbounded rays, as error against time. Per scene: a live bake of the
// whole scene, converged (the earlier view, the donor); then the cut z <= middle seen from the
// side of its cut face at 1280x720, baked live from nothing (R off) and with the donor's
// textures of the particles farther than R radii from the cut taken as stand-ins. At 0, 0.1,
// 0.25, 0.5, 1, 2, 4, ... s of baking (frames not counted) a frame of the ambient term alone
// (ambient 1, no direct light, one colour) with the live textures, its RMSE in 8-bit steps
// against the converged frame, and its hint to the bake as a session's frame would give it.
// Then the time to the visible particles' final texels and to convergence; the converged files
// of every run are compared with the first's byte for byte (stand-ins are baked again).
//
// Usage: bench_stand_ins [--n N] [--samples S] [--threads T] [--dir D] [--beyond R,R,...]
//                        [--moved F] [--kinds fireball,cylinder,random]
// --moved F: the earlier view's crop is z <= middle + F x the scene's height instead of the whole
// scene (the user moved the cut plane down).
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "HalfSpaceCut.h"
#include "live/LiveBake.h"
#include "render/Renderer.h"
#include "scene/Generators.h"

namespace vicinity {
namespace {

constexpr double kMarks[] = {0, 0.1, 0.25, 0.5, 1, 2, 4, 8, 16, 32, 64, 128};

struct View {
  CameraParams camera;
  RenderSettings settings;
};

View view_of_cut(const Scene& scene) {
  View v;
  v.camera = bench::looking_at_cut_face(scene);
  v.settings.width = 1280;
  v.settings.height = 720;
  v.settings.keep_primitives = true;
  v.settings.shading.ambient = 1.f;
  v.settings.shading.diffuse = 0.f;
  return v;
}

double rmse(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  double sq = 0;
  for (std::size_t k = 0; k < a.size(); ++k) sq += (double(a[k]) - b[k]) * (double(a[k]) - b[k]);
  return std::sqrt(sq / static_cast<double>(a.size()));
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The frame with the live textures, and the bake told what it showed (as a session's frame does).
Frame live_frame(Renderer& renderer, LiveBake& live, View& view, const SphereBvh& bvh) {
  view.settings.shading.live_textures = &live.textures();
  Frame frame = renderer.render(bvh, view.camera, view.settings);
  ViewCoverage coverage;
  coverage.measure(frame, bvh.size(), &live.textures());
  live.hint(1, coverage.hint(frame, view.camera.eye - bvh.scene().origin()));
  return frame;
}

struct Run {
  std::size_t stand_ins = 0;
  double take_s = 0, visible_final_s = 0, converged_s = 0;
  std::vector<double> error;  // per mark (kMarks)
  double converged_error = 0;
};

Run run_once(const SphereBvh& cut, const Crop& crop, const BakeSettings& settings, View view, const std::vector<std::uint8_t>* reference,
             const LiveBake* donor, std::span<const ReusePair> pairs, std::vector<std::uint8_t>* converged_frame, const std::string& file,
             double test_s = 0) {
  Run r;
  Renderer renderer;
  LiveBake live(std::shared_ptr<const SphereBvh>(&cut, [](const SphereBvh*) {}), crop, settings, {});
  double baked = 0;  // seconds of baking (and taking), frames excluded
  auto t0 = std::chrono::steady_clock::now();
  if (donor) r.stand_ins = live.take_provisional_rows(*donor->rows(), pairs);
  // Which to take (the service's approximate_reuse, timed by the caller) and taking them come
  // before the first step: the first frame waits for both.
  r.take_s = baked = test_s + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::size_t mark = 0;
  bool more = true;
  while (more) {
    if (mark < std::size(kMarks) && baked >= kMarks[mark]) {
      const Frame frame = live_frame(renderer, live, view, cut);
      const double error = reference ? rmse(frame.rgb, *reference) : 0;
      if (r.visible_final_s == 0 && frame.live_samples > 0 && frame.live_exact_samples == frame.live_samples) r.visible_final_s = baked;
      for (; mark < std::size(kMarks) && baked >= kMarks[mark]; ++mark) r.error.push_back(error);  // a long step passes several
    }
    t0 = std::chrono::steady_clock::now();
    more = live.step(nullptr);
    baked += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  r.converged_s = baked;
  if (r.visible_final_s == 0) r.visible_final_s = baked;
  const Frame last = live_frame(renderer, live, view, cut);
  r.converged_error = reference ? rmse(last.rgb, *reference) : 0;
  r.error.resize(std::size(kMarks), r.converged_error);  // the marks after convergence
  if (converged_frame) *converged_frame = last.rgb;
  live.write_file(file);
  return r;
}

// `moved`: the earlier view's crop was z <= middle + moved x the scene's height (0: the whole scene).
void run(const char* name, GeneratorKind kind, std::uint64_t n, int samples, double moved, const std::vector<double>& beyond,
         const std::filesystem::path& dir) {
  GeneratorParams p;
  p.count = n;
  const Scene scene = generate(kind, p);
  EmbreeDevice device;
  const Crop crop = bench::lower_half(scene);
  BakeSettings settings;
  settings.samples = samples;
  settings.hidden_probe = 4;  // what `vicinity serve` bakes live by default
  const Crop earlier = moved > 0 ? bench::lower_half(scene, moved) : Crop{};
  const auto before = std::make_shared<SphereBvh>(device, scene, select(scene, earlier));
  const SphereBvh cut(device, scene, select(scene, crop));
  std::vector<std::uint32_t> from(before->size()), to(cut.size());
  for (std::uint32_t k = 0; k < from.size(); ++k) from[k] = before->particle(k);
  for (std::uint32_t k = 0; k < to.size(); ++k) to[k] = cut.particle(k);

  LiveBake donor(before, earlier, settings, {});
  while (donor.step(nullptr)) {
  }
  const View view = view_of_cut(scene);
  const std::string first_file = (dir / "stand-ins-off.exr").string();
  std::vector<std::uint8_t> reference;
  const Run off = run_once(cut, crop, settings, view, nullptr, nullptr, {}, &reference, first_file);
  // Again with the reference known, so that its errors are measured like the others'.
  const Run off_measured = run_once(cut, crop, settings, view, &reference, nullptr, {}, nullptr, first_file);
  const auto row = [&](const std::string& label, const Run& r, bool same_file) {
    std::printf("| %s %llu (%zu in the cut) | %s | %.1f%% (%.3f s) |", name, static_cast<unsigned long long>(n), cut.size(), label.c_str(),
                100.0 * static_cast<double>(r.stand_ins) / static_cast<double>(cut.size()), r.take_s);
    for (std::size_t m = 0; m < 7; ++m) std::printf(" %.2f |", r.error[m]);
    std::printf(" %.2f s | %.2f s (%.2f) | %s |\n", r.visible_final_s, r.converged_s, r.converged_error, same_file ? "yes" : "NO");
    std::fflush(stdout);
  };
  (void)off;
  row("off", off_measured, true);
  for (const double r : beyond) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<ReusePair> pairs = approximate_reuse(scene, from, to, settings, r);
    const double test_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string file = (dir / "stand-ins.exr").string();
    Run with = run_once(cut, crop, settings, view, &reference, &donor, pairs, nullptr, file, test_s);
    char label[64];
    std::snprintf(label, sizeof label, "beyond %g radii (choosing %.3f s)", r, test_s);
    row(label, with, bytes_of(file) == bytes_of(first_file));
  }
}

}  // namespace
}  // namespace vicinity

int main(int argc, char** argv) {
  std::uint64_t n = 20000;
  int samples = 49, threads = 2;
  std::vector<double> beyond = {8, 16, 32};
  double moved = 0;
  std::string kinds = "fireball,cylinder,random";
  std::filesystem::path dir = std::filesystem::temp_directory_path();
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--n")) n = std::stoull(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--samples")) samples = std::stoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--threads")) threads = std::stoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--dir")) dir = argv[i + 1];
    else if (!std::strcmp(argv[i], "--moved")) moved = std::stod(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--kinds")) kinds = argv[i + 1];
    else if (!std::strcmp(argv[i], "--beyond")) {
      beyond.clear();
      std::stringstream list(argv[i + 1]);
      for (std::string r; std::getline(list, r, ',');) beyond.push_back(std::stod(r));
    }
  }
  using namespace vicinity;
  char earlier[64] = "the whole scene";
  if (moved > 0) std::snprintf(earlier, sizeof earlier, "z <= middle + %g of the height", moved);
  std::printf("a crop change (%s, converged, then z <= middle) baked live from nothing and with stand-ins beyond R radii; "
              "RMSE (8-bit steps) of a 1280x720 frame of the ambient term against the converged frame, by seconds of baking "
              "(converged: its seconds, and its frame's RMSE); "
              "16x16, S = %d, probe 4, %d threads\n\n", earlier, samples, threads);
  std::printf("| scene | stand-ins | taken (seconds to choose and take) | 0 s | 0.1 s | 0.25 s | 0.5 s | 1 s | 2 s | 4 s | visible final | converged | "
              "same file |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  tbb::task_arena arena(threads);
  arena.execute([&] {
    for (const auto& [key, name, kind] : {std::tuple{"fireball", "fireball", GeneratorKind::Fireball},
                                          std::tuple{"cylinder", "dense lattice", GeneratorKind::Cylinder},
                                          std::tuple{"random", "sparse random", GeneratorKind::Random}})
      if (("," + kinds + ",").find(std::string(",") + key + ",") != std::string::npos) run(name, kind, n, samples, moved, beyond, dir);
  });
}
