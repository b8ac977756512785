// vicinity bake SCENE -o textures.exr: bakes vicinity shading for a scene (or a crop of it) and
// streams the textures to an OpenEXR file that appears only when complete. On a terminal it
// shows a progress bar with particles, rays/s and the ETA. With --mpi, under mpirun, the ranks
// share the bake (distributed/DistributedBake.h) and rank 0 writes the same file.
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <optional>
#include <cstdio>
#include <thread>

#include "app/Args.h"
#include "app/Commands.h"
#include "app/CropArgs.h"
#include "app/LoadArgs.h"
#include "bake/BakeToFile.h"
#include "base/InputError.h"
#include "scene/Fields.h"
#include "scene/Loader.h"
#include "textures/LoadTextures.h"
#ifdef VICINITY_HAVE_MPI
#include "distributed/Collective.h"
#include "distributed/DistributedBake.h"
#endif

namespace vicinity {

namespace {

std::vector<OptionSpec> bake_options() {
  std::vector<OptionSpec> specs = load_option_specs();
  specs.push_back(step_option_spec());
  specs.insert(specs.end(), crop_option_specs().begin(), crop_option_specs().end());
  const std::vector<OptionSpec> own = {
      {"o", true, "output textures, .exr (required); with --steps a name with %d (or %05d, ...) or '*', which becomes "
                 "the step's index"},
      {"steps", true, "A:B: bake steps A..B (inclusive) of a series, one file each (-o 'ao_%03d.exr')"},
      {"texture-cache", true, "on (default) | off: decode the written file once and keep its render-ready cache beside it "
                              "(.NAME.t1.vicinity-texset), so the first `render --textures` reads that"},
      {"resolution", true, "texels per side of each particle's texture (default 16)"},
      {"samples", true, "rays per texel (default 49: a 7x7 jittered pattern)"},
      {"seed", true, "random seed (default 0); a particle's rays depend only on (seed, its id)"},
      {"threads", true, "worker threads (default: all cores)"},
      {"gamma", true, "gamma applied when the textures are loaded for rendering (default 2)"},
      {"background", true, "luminance of the uniform background (default 1)"},
      {"sky", true, "X,Y,Z: a sky gradient with this up direction instead of a uniform background"},
      {"sky-top", true, "sky luminance straight up (default 1)"},
      {"sky-bottom", true, "sky luminance straight down (default 0.2)"},
      {"max-distance", true, "rays stop after this many radii (default: unbounded)"},
      {"inside", true, "how texels inside other particles are found: exact (default: point test), back-faces (the 2004 "
                       "method: enough rays hit a back face), off"},
      {"back-face-fraction", true, "--inside back-faces: inside when at least this fraction of rays hit one (default 0.5)"},
      {"hidden-probe", true, "leave out hidden particles: N probe rays per texel first (default 0: off)"},
      {"adaptive", true, "adaptive sampling: stop a texel once its standard error is below this (default 0: off)"},
      {"adaptive-min", true, "adaptive sampling: rays per texel before the first check (default 16)"},
      {"light", true, "X,Y,Z: also bake direct light with shadows from this direction (towards the light, world frame), "
                      "kept apart from the ambient term in a `light` channel (render --baked-light)"},
      {"light-intensity", true, "--light: intensity of the baked light (default 1)"},
      {"no-culling", false, "trace every ray with Embree (no neighbour culling; for comparisons)"},
      {"quiet", false, "no progress bar"},
      {"progress-lines", false, "print 'progress DONE TOTAL' lines on stdout a few times a second (for a program that "
                                "runs the bake, e.g. the server's --bake-launcher)"},
      {"mpi", false, "under mpirun: spread the bake over the job's ranks (each loads the scene; rank 0 writes the one "
                     "file, identical to a single-process bake); --threads is then per rank"},
  };
  specs.insert(specs.end(), own.begin(), own.end());
  return specs;
}

BakeSettings settings_from(const Args& args) {
  BakeSettings s;
  const auto int_option = [&](const char* name, int& out) {
    if (const auto v = args.integer(name)) out = static_cast<int>(std::clamp<std::int64_t>(*v, -1, 1 << 30));
  };
  int_option("resolution", s.resolution);
  int_option("samples", s.samples);
  if (const auto seed = args.integer("seed")) s.seed = static_cast<std::uint64_t>(*seed);
  if (const auto g = args.number("gamma")) s.gamma = static_cast<float>(*g);
  if (const auto b = args.number("background")) s.background.uniform = static_cast<float>(*b);
  if (const auto up = args.vector("sky")) {
    s.background.sky = true;
    // Unit length, as luminance() assumes (a zero vector stays NaN, which validate() refuses).
    s.background.up = normalize(*up);
  }
  if (const auto t = args.number("sky-top")) s.background.top = static_cast<float>(*t);
  if (const auto b = args.number("sky-bottom")) s.background.bottom = static_cast<float>(*b);
  if (const auto d = args.number("max-distance")) s.max_distance = static_cast<float>(*d);
  if (const auto mode = args.value("inside")) {
    if (*mode == "exact") s.inside_test = InsideTest::exact;
    else if (*mode == "back-faces") s.inside_test = InsideTest::back_faces;
    else if (*mode == "off") s.inside_test = InsideTest::off;
    else throw UsageError("--inside must be exact, back-faces or off, got '" + *mode + "'");
  }
  if (const auto f = args.number("back-face-fraction")) s.back_face_fraction = static_cast<float>(*f);
  s.neighbour_culling = !args.flag("no-culling");
  int_option("hidden-probe", s.hidden_probe);
  if (const auto a = args.number("adaptive")) s.adaptive_tolerance = static_cast<float>(*a);
  int_option("adaptive-min", s.adaptive_min);
  if (const auto l = args.vector("light")) {
    s.light = BakedLight{};
    s.light->direction = *l;
    if (const auto i = args.number("light-intensity")) s.light->intensity = static_cast<float>(*i);
  } else if (args.value("light-intensity")) {
    throw UsageError("--light-intensity needs --light X,Y,Z");
  }
  if (const std::string problem = s.validate(); !problem.empty()) throw UsageError(problem);
  return s;
}

std::string duration(double seconds) {
  char buf[32];
  const long s = static_cast<long>(seconds + 0.5);
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%lds", s);
  return buf;
}

void draw_progress(const BakeProgress& progress, std::size_t total, double seconds) {
  const std::uint64_t done = progress.particles_done.load();
  const double fraction = total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
  const int width = 30, filled = static_cast<int>(fraction * width);
  const double rate = seconds > 0 ? static_cast<double>(progress.rays.load()) / seconds : 0;
  const std::string eta = fraction > 0 ? duration(seconds * (1 - fraction) / fraction) : "?";
  std::fprintf(stderr, "\r[%.*s%*s] %5.1f%%  %llu/%zu particles  %.2f Mrays/s  ETA %s   ", filled,
               "##############################", width - filled, "", 100 * fraction,
               static_cast<unsigned long long>(done), total, rate / 1e6, eta.c_str());
}

void print_summary(std::size_t particles, const BakeSettings& settings, double seconds, const BakeResult& result,
                   const std::string& out) {
  std::printf("baked %zu particles (%dx%d texels, %d samples): %.1f s, %llu rays (%.2f Mrays/s, %.1f%% answered by "
              "neighbour culling), %llu inside texels, %llu hidden particles left out -> %s\n",
              particles, settings.resolution, settings.resolution, settings.samples, seconds,
              static_cast<unsigned long long>(result.rays), static_cast<double>(result.rays) / seconds / 1e6,
              result.rays ? 100.0 * static_cast<double>(result.culled_rays) / static_cast<double>(result.rays) : 0.0,
              static_cast<unsigned long long>(result.inside_texels), static_cast<unsigned long long>(result.hidden_particles),
              out.c_str());
  if (settings.light)
    std::printf("baked direct light: %llu shadow rays (%.1f%% answered by neighbour culling), max %.4g\n",
                static_cast<unsigned long long>(result.light_rays),
                result.light_rays ? 100.0 * static_cast<double>(result.light_culled_rays) / static_cast<double>(result.light_rays) : 0.0,
                static_cast<double>(result.light_max));
}

// The command line of a bake, checked (UsageError otherwise).
struct BakeCommandLine {
  Args args;
  std::string out;
  BakeSettings settings;
  Crop crop;
  int threads = tbb::task_arena::automatic;
  bool show_progress = false;
  bool progress_lines = false;
};

// One machine-readable progress line (--progress-lines), flushed at once.
void print_progress_line(std::uint64_t done, std::uint64_t total) {
  std::printf("progress %llu %llu\n", static_cast<unsigned long long>(done), static_cast<unsigned long long>(total));
  std::fflush(stdout);
}

BakeCommandLine parse_bake(int argc, char** argv) {
  const std::vector<OptionSpec> specs = bake_options();
  Args args("bake", specs, argc, argv, 2);
  if (args.positionals().size() != 1) throw UsageError("usage: vicinity bake SCENE -o textures.exr [options]\n" + Args::help_text(specs));
  const auto out = args.value("o");
  if (!out || out->size() < 4 || out->compare(out->size() - 4, 4, ".exr") != 0)
    throw UsageError("vicinity bake needs -o FILE.exr");
  BakeSettings settings = settings_from(args);
  Crop crop = crop_from(args);
  const int threads = static_cast<int>(args.integer("threads").value_or(std::int64_t{tbb::task_arena::automatic}));
  if (threads != tbb::task_arena::automatic && (threads < 1 || threads > 4096)) throw UsageError("--threads must be 1..4096");
  const bool show_progress = !args.flag("quiet") && ::isatty(STDERR_FILENO);
  const bool progress_lines = args.flag("progress-lines");
  if (args.value("steps") && args.flag("mpi")) throw UsageError("--steps with --mpi: run one mpirun per step (--step K)");
  if (const auto cache = args.value("texture-cache"); cache && *cache != "on" && *cache != "off")
    throw UsageError("--texture-cache must be on or off, got '" + *cache + "'");
  return {std::move(args), *out, std::move(settings), std::move(crop), threads, show_progress, progress_lines};
}

// After a bake wrote `out`: its render-ready cache beside it (textures/LoadTextures.h), unless
// --texture-cache off.
void write_cache_after_bake(const BakeCommandLine& line, tbb::task_arena& arena, const std::string& out, std::size_t particles) {
  if (line.args.value("texture-cache").value_or("on") == "off") return;
  const auto c0 = std::chrono::steady_clock::now();
  bool cached = false;
  arena.execute([&] { cached = write_texture_cache_for(out, particles); });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  if (cached) std::printf("texture cache written in %.2f s: the first render --textures reads it\n", seconds);
}

#ifdef VICINITY_HAVE_MPI
// Every rank runs this with the same arguments; rank 0 alone shows progress and the summary.
int run_bake_mpi(const MpiSession& session, const BakeCommandLine& line) {
  const Args& args = line.args;
  const BakeSettings& settings = line.settings;
  const std::string& out = line.out;
  DistributedBakeOptions options;
  options.threads = line.threads;

  if (session.rank() == 0 && (line.show_progress || line.progress_lines))
    options.progress = [&line](std::uint64_t written, std::uint64_t total, double seconds) {
      if (line.progress_lines) print_progress_line(written, total);
      if (!line.show_progress) return;
      const double fraction = total ? static_cast<double>(written) / static_cast<double>(total) : 1.0;
      const int width = 30, filled = static_cast<int>(fraction * width);
      const std::string eta = fraction > 0 ? duration(seconds * (1 - fraction) / fraction) : "?";
      std::fprintf(stderr, "\r[%.*s%*s] %5.1f%%  %llu/%llu particles written  ETA %s   ", filled, "##############################",
                   width - filled, "", 100 * fraction, static_cast<unsigned long long>(written),
                   static_cast<unsigned long long>(total), eta.c_str());
    };
  const auto t0 = std::chrono::steady_clock::now();
  const DistributedBakeReport report = distributed_bake(
      session, [&] { return load_input_scene(args.positionals()[0], args); }, line.crop, settings, out, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (session.rank() != 0) return 0;
  if (line.show_progress) std::fputc('\n', stderr);
  print_summary(report.particles, settings, seconds, report.result, out);
  std::string per_rank;
  for (const std::uint64_t p : report.particles_per_rank) per_rank += (per_rank.empty() ? "" : " ") + std::to_string(p);
  std::printf("mpi: %d ranks, chunks of %zu particles (%zu per take, at most %zu buffered); particles baked per rank: %s\n",
              session.size(), report.chunk_particles, report.chunks_per_take, report.window_chunks, per_rank.c_str());
  tbb::task_arena arena(line.threads);  // rank 0 alone: the other ranks are done
  write_cache_after_bake(line, arena, out, report.particles);
  return 0;
}
#endif


// One scene baked to `out` on `line.threads` threads, with the progress bar and the summary.
void bake_scene(const BakeCommandLine& line, const Scene& scene, const std::string& out, EmbreeDevice& device) {
  const BakeSettings& settings = line.settings;
  const Crop& crop = line.crop;
  tbb::task_arena arena(line.threads);
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  BakeProgress progress;
  BakeResult result;
  std::size_t particles = 0;
  std::exception_ptr failure;
  std::atomic<bool> finished{false};

  std::thread worker([&] {
    try {
      arena.execute([&] {
        const SphereBvh bvh(device, scene, select(scene, crop));
        particles = bvh.size();
        result = bake_to_file(bvh, crop, settings, progress, out);
      });
    } catch (...) {
      failure = std::current_exception();
    }
    finished = true;
  });
  while (!finished) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    if (line.show_progress && particles > 0) draw_progress(progress, particles, elapsed());
    if (line.progress_lines && particles > 0) print_progress_line(progress.particles_done.load(), particles);
  }
  worker.join();
  if (line.show_progress) std::fputc('\n', stderr);
  if (failure) std::rethrow_exception(failure);
  print_summary(particles, settings, elapsed(), result, out);
  if (!result.cancelled) write_cache_after_bake(line, arena, out, particles);
}

// The file for step k: -o's '*' or printf-style %d / %0Nd replaced by k; nullopt when -o has
// no such placeholder.
std::optional<std::string> step_output(const std::string& pattern, std::size_t k) {
  if (const std::size_t star = pattern.find('*'); star != std::string::npos)
    return pattern.substr(0, star) + std::to_string(k) + pattern.substr(star + 1);
  const std::size_t percent = pattern.find('%');
  if (percent == std::string::npos) return std::nullopt;
  std::size_t end = percent + 1;
  while (end < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[end]))) ++end;
  if (end >= pattern.size() || pattern[end] != 'd' || end - percent > 4) return std::nullopt;
  const std::string width = pattern.substr(percent + 1, end - percent - 1);
  std::string number = std::to_string(k);
  if (!width.empty() && width[0] == '0' && number.size() < std::stoul(width)) number.insert(0, std::stoul(width) - number.size(), '0');
  return pattern.substr(0, percent) + number + pattern.substr(end + 1);
}

// --steps A:B: one bake per step, each its own file (a step that does not load stops the run
// with its file and line; the files of the steps before it are complete).
int bake_steps(const BakeCommandLine& line, const std::string& range, EmbreeDevice& device) {
  const Args& args = line.args;
  if (args.integer("step") || args.integer("timestep")) throw UsageError("--steps A:B and --step/--timestep both choose steps: give one");
  const std::size_t colon = range.find(':');
  std::int64_t first = -1, last = -1;
  if (colon == std::string::npos || !parse_integer(range.substr(0, colon), first) || !parse_integer(range.substr(colon + 1), last) ||
      first < 0 || last < first)
    throw UsageError("--steps needs A:B with 0 <= A <= B, got '" + range + "'");
  if (!step_output(line.out, 0) && first != last)
    throw UsageError("--steps " + range + " writes one file per step: -o needs %d (e.g. ao_%03d.exr) or '*'");
  SeriesOptions options;
  options.load = load_options_from(args);
  const SceneSeries series(args.positionals()[0], options);
  if (static_cast<std::size_t>(last) >= series.size())
    throw UsageError("--steps " + range + ": " + steps_of(series));
  for (auto k = static_cast<std::size_t>(first); k <= static_cast<std::size_t>(last); ++k) {
    const std::string out = step_output(line.out, k).value_or(line.out);
    std::printf("step %zu of %s -> %s\n", k, series.source().c_str(), out.c_str());
    bake_scene(line, series.load_step(k).scene, out, device);
  }
  return 0;
}

}  // namespace

int run_bake(int argc, char** argv) {
#ifdef VICINITY_HAVE_MPI
  // Under mpirun, MPI starts before the command line is checked, so a bad option ends every rank
  // with the same message through the ranks' agreement rather than by mpirun killing the others.
  const bool wants_mpi = std::any_of(argv + 2, argv + argc, [](const char* a) { return std::strcmp(a, "--mpi") == 0; });
  if (wants_mpi && MpiSession::launched_by_mpirun()) {
    MpiSession session(argc, argv);
    // An error every rank agreed on (a bad option, a missing scene) is said by every rank before
    // any of them leaves MPI: mpirun kills the other ranks as soon as one exits non-zero, so a
    // rank that printed after MPI_Finalize (main's handler) could be killed before it spoke.
    const auto say_on_every_rank = [](const char* message, int code) {
      std::fprintf(stderr, "vicinity bake: %s\n", message);
      std::fflush(stderr);
      distributed::polite_barrier();
      return code;
    };
    std::optional<BakeCommandLine> line;
    std::optional<distributed::Failure> failure;
    try {
      line.emplace(parse_bake(argc, argv));
    } catch (const UsageError& e) {
      failure = distributed::Failure{2, e.what()};
    } catch (const InputError& e) {
      failure = distributed::Failure{1, e.what()};
    }
    if (const auto agreed = distributed::agree_on(failure)) return say_on_every_rank(agreed->message.c_str(), agreed->code);
    try {
      return run_bake_mpi(session, *line);
    } catch (const InputError& e) {  // agreed by distributed_bake: every rank throws it
      return say_on_every_rank(e.what(), 1);
    }
  }
#endif
  const BakeCommandLine line = parse_bake(argc, argv);
  const Args& args = line.args;
  if (args.flag("mpi")) {
#ifdef VICINITY_HAVE_MPI
    throw UsageError("--mpi needs to be started by mpirun: mpirun -np N vicinity bake --mpi SCENE -o FILE.exr [options]");
#else
    throw UsageError("--mpi: this vicinity was built without MPI (install libopenmpi-dev and configure with -DVICINITY_MPI=ON)");
#endif
  }

  EmbreeDevice device;
  if (const auto steps = args.value("steps")) return bake_steps(line, *steps, device);
  const Scene scene = load_input_scene(args.positionals()[0], args);
  bake_scene(line, scene, line.out, device);
  return 0;
}

}  // namespace vicinity
