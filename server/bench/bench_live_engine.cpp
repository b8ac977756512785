// bench_live_engine: the live bake's engine (live/LiveBake.h) against `vicinity bake` of the
// same crop, in one process with no server: where a live bake's time goes. Per scene, the crop
// z <= middle (a half-space cut) seen from the side of the cut face at 1280x720:
//   baseline  bake_to_file() of the crop (what the CLI does);
//   live      the visible particles' estimates (a frame's id buffer as the hint), then a frame
//             with the live textures and its texel demand as the next hint, then steps until
//             the view reads final texels only ("visible final": rendered again to check), then
//             until the crop converged, then build_texture_set() (what sessions switch to) and write_file().
// Each phase in wall seconds and in CPU seconds of the process (getrusage: every thread), and
// as a ratio to the baseline. The files are compared byte for byte.
//
// Usage: bench_live_engine [--n N] [--kind fireball|cylinder|random] [--threads T] [--dir D]
#include <sys/resource.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "HalfSpaceCut.h"
#include "bake/BakeToFile.h"
#include "live/LiveBake.h"
#include "render/Renderer.h"
#include "scene/Generators.h"
#include "textures/LoadTextures.h"

namespace vicinity {
namespace {

struct Clock {
  std::chrono::steady_clock::time_point wall0 = std::chrono::steady_clock::now();
  double cpu0 = cpu();
  static double cpu() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  }
  double wall() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(); }
  double cpu_used() const { return cpu() - cpu0; }
};

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

ViewHint hint_of(const Frame& frame, const SphereBvh& bvh, const CameraParams& camera) {
  ViewCoverage coverage;
  coverage.measure(frame, bvh.size(), nullptr);
  return coverage.hint(frame, camera.eye - bvh.scene().origin());
}

void run(const char* kind_name, GeneratorKind kind, std::uint64_t n, int threads, const std::filesystem::path& dir) {
  GeneratorParams p;
  p.count = n;
  const Scene scene = generate(kind, p);
  EmbreeDevice device;
  const Crop crop = bench::lower_half(scene);
  const auto bvh = std::make_shared<SphereBvh>(device, scene, select(scene, crop));
  BakeSettings settings;
  settings.hidden_probe = 4;  // what `vicinity serve` bakes live by default
  const CameraParams camera = bench::looking_at_cut_face(scene);
  RenderSettings rs;
  rs.width = 1280;
  rs.height = 720;
  rs.keep_primitives = true;

  tbb::task_arena arena(threads);
  arena.execute([&] {
    const std::string cli = (dir / "engine-cli.exr").string(), live_file = (dir / "engine-live.exr").string();
    Clock base;
    BakeProgress progress;
    bake_to_file(*bvh, crop, settings, progress, cli);
    const double base_wall = base.wall(), base_cpu = base.cpu_used();

    Renderer renderer;
    Clock live_clock;
    LiveBake live(bvh, crop, settings, {});
    live.hint(1, hint_of(renderer.render(*bvh, camera, rs), *bvh, camera));
    while (live.milestones() == 0 && live.step(nullptr)) {
    }
    const double estimated_wall = live_clock.wall(), estimated_cpu = live_clock.cpu_used();
    rs.shading.live_textures = &live.textures();
    const Frame first = renderer.render(*bvh, camera, rs);
    const ViewHint first_hint = hint_of(first, *bvh, camera);
    live.hint(1, first_hint);
    while (live.milestones() == 1 && live.step(nullptr)) {
    }
    const double final_wall = live_clock.wall(), final_cpu = live_clock.cpu_used();
    const Frame check = renderer.render(*bvh, camera, rs);
    while (live.step(nullptr)) {
    }
    const double converged_wall = live_clock.wall(), converged_cpu = live_clock.cpu_used();
    // As the service: the TextureSet the sessions switch to, then the file (the saver thread's).
    const TextureSet set = live.build_texture_set(kDefaultTextureTolerance, kDefaultTextureStorage);
    const double set_wall = live_clock.wall(), set_cpu = live_clock.cpu_used();
    live.write_file(live_file);
    const double written_wall = live_clock.wall(), written_cpu = live_clock.cpu_used();

    const auto cell = [&](double wall, double cpu) {
      std::printf(" %.2f s / %.2f s (%.3fx / %.3fx) |", wall, cpu, wall / base_wall, cpu / base_cpu);
    };
    std::printf("| %s %llu | %zu | %zu | %.1f%% | %.2f s / %.2f s |", kind_name, static_cast<unsigned long long>(n), bvh->size(),
                first_hint.visible.size(), 100.0 * static_cast<double>(first.live_demand.size()) /
                static_cast<double>(std::max<std::size_t>(1, first_hint.visible.size()) * static_cast<std::size_t>(settings.resolution * settings.resolution)),
                base_wall, base_cpu);
    cell(estimated_wall, estimated_cpu);
    cell(final_wall, final_cpu);
    cell(converged_wall, converged_cpu);
    cell(set_wall, set_cpu);
    cell(written_wall, written_cpu);
    std::printf(" %.3fx | %s | %s |\n", static_cast<double>(live.rays()) / static_cast<double>(std::max<std::uint64_t>(1, progress.rays.load())),
                check.live_exact_samples == check.live_samples ? "yes" : "NO", bytes_of(live_file) == bytes_of(cli) ? "yes" : "NO");
    std::fflush(stdout);
    (void)set;
  });
}

}  // namespace
}  // namespace vicinity

int main(int argc, char** argv) {
  std::uint64_t n = 200000;
  int threads = 2;
  std::string kind = "fireball";
  std::filesystem::path dir = std::filesystem::temp_directory_path();
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--n")) n = std::stoull(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--threads")) threads = std::stoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--kind")) kind = argv[i + 1];
    else if (!std::strcmp(argv[i], "--dir")) dir = argv[i + 1];
  }
  using namespace vicinity;
  const GeneratorKind k = kind == "cylinder" ? GeneratorKind::Cylinder : kind == "random" ? GeneratorKind::Random : GeneratorKind::Fireball;
  std::printf("live bake engine against bake_to_file of the same crop (z <= middle), 16x16, S = 49, probe 4, %d threads; "
              "wall / CPU seconds (ratio to the file bake)\n\n", threads);
  std::printf("| scene | crop | visible | demanded footprints per visible texel | file bake | visible estimated | visible final | "
              "crop converged | + TextureSet | + file written | rays traced (ratio) | view final | same file |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  run(kind.c_str(), k, n, threads, dir);
}
