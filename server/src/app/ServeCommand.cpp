// vicinity serve --scene FILE [options]: the render server (net/Server.h, docs/SERVER.md).
// Loads the scene (and baked textures for one crop, checked as `vicinity render` checks them),
// or opens a series of timesteps as a StepCache (its initial step loaded and held), into the
// scene catalog, opens the bake job queue in --state-dir (recovering what a crash left)
// and starts its runner, prints exactly one line "vicinity serve: listening on http://HOST:PORT/"
// to stdout, then serves until SIGINT or SIGTERM. Signals are blocked in every thread and taken by sigwait() on a small
// thread of their own, which calls Server::stop(): no signal handler, no global flag.
#include <malloc.h>
#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <thread>

#include "app/Args.h"
#include "app/Commands.h"
#include "app/CropArgs.h"
#include "app/LoadArgs.h"
#include "base/InputError.h"
#include "catalog/SceneCatalog.h"
#include "catalog/StepCache.h"
#include "jobs/JobRunner.h"
#include "jobs/JobStore.h"
#include "jobs/LauncherBake.h"
#include "net/Server.h"
#include "scene/Fields.h"
#include "scene/Loader.h"
#include "scene/SceneHash.h"
#include "render/Camera.h"
#include "scene/SceneStats.h"
#include "scene/Series.h"
#include "textures/LoadTextures.h"

namespace vicinity {

namespace {

std::vector<OptionSpec> serve_options() {
  std::vector<OptionSpec> specs = load_option_specs();
  specs.push_back(step_option_spec());
  specs.insert(specs.end(), crop_option_specs().begin(), crop_option_specs().end());
  const std::vector<OptionSpec> own = {
      {"scene", true, "the particle file to serve (required); a multi-step dump or XYZ file, a pattern 'run/frame_*.ply' "
                      "or a directory is served as a series of timesteps (--step / --timestep: the first shown)"},
      {"follow", false, "a series: pick up the steps a running simulation appends (polled twice a second)"},
      {"step-cache", true, "a series: MiB of loaded steps kept for prefetch and sharing beyond those shown (default 1024)"},
      {"prefetch", true, "a series: steps loaded ahead of the one shown, in the direction of travel (default: the loader "
                         "threads, at least 2; 0 off)"},
      {"textures", true, "baked vicinity shading (.exr) for the crop given by --crop-box/--crop-attribute"},
      {"texture-storage", true, "full | compact | codebook: textures in memory as baked (default), their full-resolution ones at half "
                                "resolution (a quarter of the memory), or as codewords of a per-scene codebook where they fit one, else at "
                                "4x4 or half resolution (render --texture-storage): --textures, bake results, live AO"},
      {"listen", true, "HOST:PORT (default 127.0.0.1:8080; port 0 picks a free one)"},
      {"web", true, "static client directory (default: the repository's web/dist, else web/)"},
      {"data", true, "directory whose particle files POST /api/v1/scenes may load (default: none)"},
      {"state-dir", true, "bake job database and results (default: a temporary directory, removed at exit)"},
      {"max-queued", true, "bake jobs queued at most; more get 429 (default 64)"},
      {"bake-threads", true, "threads of the low-priority bake arenas, of jobs and of live AO (default: all cores)"},
      {"bake-launcher", true, "run each bake job as `CMD vicinity bake --mpi ...` (e.g. \"mpirun -np 64 --hostfile hosts\") "
                              "instead of in this process"},
      {"token", true, "required on every request (Authorization: Bearer T or ?token=T); needed off loopback"},
      {"threads", true, "render worker threads (default: all cores)"},
      {"max-message-bytes", true, "largest client message accepted (default 65536)"},
      {"max-viewport", true, "largest viewport WxH (default 3840x2160)"},
      {"max-sessions", true, "most WebSocket sessions at once (default 16)"},
      {"refine-ms", true, "camera rest before an interactive view is refined to lossless (default 150)"},
      {"frame-deadline", true, "seconds a frame may render before it fails with RENDER_FAILED and frees its worker (default 10; 0: none)"},
      {"live-ao", true, "on | off: bake the AO of a crop without textures in memory while it is viewed (default on)"},
      {"live-ao-memory", true, "MiB for all live bakes and their BVHs; beyond it the least recently viewed go (default 2048)"},
      {"live-ao-resolution", true, "texels per side of live textures (default 16)"},
      {"live-ao-samples", true, "rays per texel of live textures (default 49)"},
      {"live-ao-probe", true, "hidden-particle probe rays per texel of live bakes (default 4; 0 off)"},
      {"live-ao-seed", true, "random seed of live bakes (default 0)"},
      {"live-ao-max-distance", true, "rays of live bakes stop after this many radii (default: unbounded); bounded, a crop "
                                     "change keeps the textures it provably did not change"},
      {"live-ao-reuse-beyond", true, "unbounded rays: after a crop or step change, show the earlier bake's textures of particles "
                                     "farther than this many radii from the change until they are baked again (approximate; default off)"},
      {"live-ao-refresh-ms", true, "how often a view is re-rendered while its live textures improve (default 250)"},
      {"up-axis", true, "x, y, z, -x, -y or -z: the scene's up for the default camera (default z)"},
      {"frame", true, "crop (default) or scene: what the default camera frames"},
  };
  specs.insert(specs.end(), own.begin(), own.end());
  return specs;
}

std::filesystem::path default_web_dir() {
  const std::filesystem::path repo = VICINITY_SOURCE_ROOT;
  std::error_code ec;
  if (std::filesystem::is_directory(repo / "web" / "dist", ec)) return repo / "web" / "dist";
  return repo / "web";
}

void parse_listen(const std::string& text, net::ServerConfig& config) {
  const std::size_t colon = text.rfind(':');
  std::int64_t port = -1;
  if (colon == std::string::npos || colon == 0 || !parse_integer(text.substr(colon + 1), port) || port < 0 || port > 65535)
    throw UsageError("--listen needs HOST:PORT with a port 0..65535, got '" + text + "'");
  config.host = text.substr(0, colon);
  if (config.host.size() > 2 && config.host.front() == '[' && config.host.back() == ']')
    config.host = config.host.substr(1, config.host.size() - 2);  // [::1]
  config.port = static_cast<int>(port);
}

std::int64_t positive(const Args& args, const char* name, std::int64_t fallback, std::int64_t max) {
  const auto v = args.integer(name);
  if (!v) return fallback;
  if (*v < 1 || *v > max) throw UsageError(std::string("--") + name + " must be 1.." + std::to_string(max));
  return *v;
}

// What every session may do: limits, refinement, deadline, live AO, the default camera.
session::SessionConfig session_config_from(const Args& args) {
  session::SessionConfig c;
  c.max_message_bytes = static_cast<std::uint32_t>(positive(args, "max-message-bytes", c.max_message_bytes, 64 << 20));
  if (const auto size = args.value("max-viewport")) {
    const std::size_t x = size->find('x');
    std::int64_t w = 0, h = 0;
    if (x == std::string::npos || !parse_integer(size->substr(0, x), w) || !parse_integer(size->substr(x + 1), h) || w < 1 ||
        h < 1 || w > 16384 || h > 16384)
      throw UsageError("--max-viewport needs WxH within 16384x16384, got '" + *size + "'");
    c.max_viewport_width = static_cast<std::uint32_t>(w);
    c.max_viewport_height = static_cast<std::uint32_t>(h);
  }
  if (const auto ms = args.number("refine-ms")) {
    if (!(*ms >= 0 && *ms <= 60000)) throw UsageError("--refine-ms must be 0..60000");
    c.refine_delay_ms = *ms;
  }
  if (const auto s = args.number("frame-deadline")) {
    if (!(*s >= 0 && *s <= 3600)) throw UsageError("--frame-deadline must be 0..3600 seconds");
    c.frame_deadline_ms = *s * 1000;
  }
  if (const auto live = args.value("live-ao")) {
    if (*live != "on" && *live != "off") throw UsageError("--live-ao must be on or off, got '" + *live + "'");
    c.live.enabled = *live == "on";
  }
  c.live.memory_limit = static_cast<std::size_t>(positive(args, "live-ao-memory", 2048, std::int64_t{1} << 30)) << 20;
  c.live.settings.resolution = static_cast<int>(positive(args, "live-ao-resolution", c.live.settings.resolution, 64));
  c.live.settings.samples = static_cast<int>(positive(args, "live-ao-samples", c.live.settings.samples, 65536));
  if (const auto probe = args.integer("live-ao-probe")) {
    if (*probe < 0 || *probe > 64) throw UsageError("--live-ao-probe must be 0..64");
    c.live.settings.hidden_probe = static_cast<int>(*probe);
  }
  if (const auto seed = args.integer("live-ao-seed")) {
    if (*seed < 0) throw UsageError("--live-ao-seed must be >= 0");
    c.live.settings.seed = static_cast<std::uint64_t>(*seed);
  }
  if (const auto d = args.number("live-ao-max-distance")) {
    if (!(*d > 0 && *d <= 1e6)) throw UsageError("--live-ao-max-distance must be > 0 (radii)");
    c.live.settings.max_distance = static_cast<float>(*d);
  }
  if (const auto r = args.number("live-ao-reuse-beyond")) {
    if (!(*r > 0 && *r <= 1e6)) throw UsageError("--live-ao-reuse-beyond must be > 0 (radii)");
    if (c.live.settings.max_distance)
      throw UsageError("--live-ao-reuse-beyond is for unbounded rays; with --live-ao-max-distance a crop change keeps what it provably did not change");
    c.live.reuse_beyond = *r;
  }
  c.live.threads = static_cast<int>(positive(args, "bake-threads", tbb::task_arena::automatic, 4096));  // as the job runner's
  c.live.notify_interval = std::chrono::milliseconds(positive(args, "live-ao-refresh-ms", c.live.notify_interval.count(), 60000));
  c.live.texture_storage = texture_storage_from(args);
  if (const auto name = args.value("up-axis")) {
    const auto axis = up_axis_from_name(*name);
    if (!axis) throw UsageError("--up-axis must be x, y, z, -x, -y or -z, got '" + *name + "'");
    c.up_axis = *axis;
  }
  const std::string frame = args.value("frame").value_or("crop");
  if (frame != "crop" && frame != "scene") throw UsageError("--frame must be crop or scene, got '" + frame + "'");
  c.frame_whole_scene = frame == "scene";
  return c;
}

net::ServerConfig config_from(const Args& args) {
  net::ServerConfig c;
  if (const auto listen = args.value("listen")) parse_listen(*listen, c);
  c.web_dir = args.value("web") ? std::filesystem::path(*args.value("web")) : default_web_dir();
  if (const auto data = args.value("data")) c.data_dir = *data;
  c.token = args.value("token").value_or("");
  c.threads = static_cast<int>(positive(args, "threads", 0, 4096));
  c.max_sessions = static_cast<int>(positive(args, "max-sessions", c.max_sessions, 10000));
  c.session = session_config_from(args);
  return c;
}

// The state directory when none is given: jobs then last as long as the server.
class TemporaryStateDir {
 public:
  TemporaryStateDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "vicinity-state-XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a temporary state directory");
    path_ = pattern;
  }
  ~TemporaryStateDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TemporaryStateDir(const TemporaryStateDir&) = delete;
  TemporaryStateDir& operator=(const TemporaryStateDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// A series' id: the file's stem, a pattern's name without its wildcards, a directory's name.
std::string series_stem(const std::string& source) {
  std::filesystem::path p(source);
  std::error_code ec;
  if (std::filesystem::is_directory(p, ec)) return std::filesystem::absolute(p, ec).lexically_normal().filename().string();
  std::string stem = p.stem().string();
  stem.erase(std::remove_if(stem.begin(), stem.end(), [](char c) { return c == '*' || c == '?' || c == '[' || c == ']'; }),
             stem.end());
  while (!stem.empty() && (stem.back() == '_' || stem.back() == '-' || stem.back() == '.')) stem.pop_back();
  return stem.empty() ? p.parent_path().filename().string() : stem;
}

// `--scene` as a series when it is one (several steps in one file, a pattern, a directory);
// null for a single scene, which keeps the plain load (and its --timestep).
std::shared_ptr<StepCache> open_series(const std::string& source, const Args& args, const LoadOptions& load_options,
                                       const std::filesystem::path& state_dir, const Crop& crop, EmbreeDevice& device,
                                       const SceneCatalog& catalog) {
  const bool numbered = names_numbered_series(source);
  if (!numbered && !args.integer("step") && !args.flag("follow")) {
    // Only multi-step dumps and XYZ files can be series; other single files load as before.
    const Format format = load_options.format != Format::Auto ? load_options.format : detect_format(source);
    if (format != Format::Lammps && format != Format::Xyz) return nullptr;
  }
  SeriesOptions options;
  options.load = load_options;
  options.state_dir = state_dir;
  auto series = std::make_shared<SceneSeries>(source, options);
  for (const std::string& problem : series->problems()) std::fprintf(stderr, "vicinity serve: %s\n", problem.c_str());
  if (series->size() < 2 && !numbered && !args.flag("follow") && !args.integer("step")) return nullptr;
  StepCacheConfig config;
  config.prefetch = std::max(2, config.loader_threads);  // keeps every loader busy while playing
  config.memory_limit = static_cast<std::size_t>(positive(args, "step-cache", 1024, std::int64_t{1} << 30)) << 20;
  if (const auto prefetch = args.integer("prefetch")) {
    if (*prefetch < 0 || *prefetch > 64) throw UsageError("--prefetch must be 0..64");
    config.prefetch = static_cast<int>(*prefetch);
  }
  config.follow = args.flag("follow");
  config.initial_step = chosen_step(*series, args);
  if (config.initial_step >= series->size())
    throw UsageError("--step " + std::to_string(config.initial_step) + ": " + steps_of(*series));
  const SeriesOpenReport& report = series->open_report();
  std::fprintf(stderr, "vicinity serve: series %s: %zu steps, %s in %.3f s\n", source.c_str(), series->size(),
               report.from_index ? "listed from its index" : "indexed", report.seconds);
  return std::make_shared<StepCache>(catalog.free_id(series_stem(source)), std::move(series), crop, load_options, device,
                                     config);
}

}  // namespace

int run_serve(int argc, char** argv) {
  const std::vector<OptionSpec> specs = serve_options();
  const Args args("serve", specs, argc, argv, 2);
  if (!args.positionals().empty() || !args.value("scene"))
    throw UsageError("usage: vicinity serve --scene FILE [options]\n" + Args::help_text(specs));
  const net::ServerConfig config = config_from(args);
  const Crop crop = crop_from(args);

  // Before any thread exists (TBB, Embree, lws), so every thread inherits the mask and only
  // the sigwait() thread below ever sees SIGINT / SIGTERM.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);  // a client that hangs up is a closed socket, not a dead server
  // Every render allocates a Frame of several MiB (colour, depth, overlay). Above glibc's mmap
  // threshold each would be a fresh mapping whose every page faults again, frame after frame
  // (about 8% of a 1M-particle 1280x720 render here); kept in the heap they are reused. Freed
  // heap beyond 64 MiB is still returned to the system.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);

  std::optional<TemporaryStateDir> temporary;
  std::filesystem::path state_dir;
  if (const auto dir = args.value("state-dir")) {
    state_dir = *dir;
  } else {
    temporary.emplace();
    state_dir = temporary->path();
    std::fprintf(stderr, "vicinity serve: bake jobs are kept in %s until the server stops (--state-dir keeps them)\n",
                 state_dir.c_str());
  }

  EmbreeDevice device;
  // One texture storage for everything the server holds (its --textures, bake results, live AO's
  // converged sets): the live config carries it, as it must match a loaded file's set.
  SceneCatalog catalog(device, config.data_dir, config.session.live.texture_storage);
  const std::string scene_path = *args.value("scene");
  const LoadOptions load_options = load_options_from(args);
  std::shared_ptr<const CatalogScene> initial;
  // The initial crop's BVH stays built for the server's lifetime: the first frame of every
  // session that keeps the default crop needs no build.
  std::shared_ptr<const SphereBvh> warm;
  if (std::shared_ptr<StepCache> steps = open_series(scene_path, args, load_options, state_dir, crop, device, catalog)) {
    if (args.value("textures"))
      throw UsageError("--textures is for a single scene: bake a series' steps with POST /api/v1/bakes {\"scene\": \"" +
                       steps->id() + "\", \"steps\": {...}}");
    initial = steps->get(steps->initial_step());  // held for the server's lifetime, as its BVH
    catalog.add_series(steps);
  } else {
    const std::shared_ptr<CatalogScene> scene = catalog.make(scene_path, load_scene(scene_path, load_options), crop);
    scene->load_options = load_options;
    warm = scene->bvhs.get(crop, describe(crop));
    if (const auto path = args.value("textures"))
      scene->textures = std::make_shared<const SceneTextures>(
          load_textures_for(*path, scene->scene, crop, warm->size(), kDefaultTextureTolerance, config.session.live.texture_storage), crop);
    catalog.add(scene);
    initial = scene;
  }
  if (!warm) warm = initial->bvhs.get(crop, describe(crop));

  JobLimits limits;
  limits.max_queued = static_cast<std::size_t>(positive(args, "max-queued", static_cast<std::int64_t>(limits.max_queued), 100000));
  JobStore jobs(state_dir, limits);
  // The scenes loaded over REST before a restart, with their ids, so their queued jobs still run.
  catalog.persist_to(state_dir / "scenes.tsv");
  const SceneCatalog::Restored restored = catalog.restore();  // with the defaults, as POST loaded them
  if (restored.loaded > 0) std::fprintf(stderr, "vicinity serve: restored %zu scenes loaded before\n", restored.loaded);
  for (const std::string& error : restored.errors)
    std::fprintf(stderr, "vicinity serve: could not restore a scene loaded before: %s\n", error.c_str());
  const JobStore::Recovery recovered = jobs.recover();
  if (recovered.requeued + recovered.cancelled + recovered.failed > 0)
    std::fprintf(stderr, "vicinity serve: recovered the bake queue: %zu restarted, %zu cancelled, %zu failed (file missing)\n",
                 recovered.requeued, recovered.cancelled, recovered.failed);
  JobRunnerConfig runner_config;
  runner_config.threads = static_cast<int>(positive(args, "bake-threads", tbb::task_arena::automatic, 4096));
  BakeFunction bake = registry_bake_function(catalog, config.session.live.texture_storage);
  if (const auto launcher = args.value("bake-launcher")) {
    LauncherConfig launch;
    launch.launcher = split_command(*launcher);
    if (launch.launcher.empty()) throw UsageError("--bake-launcher needs a command, e.g. \"mpirun -np 4\"");
    std::error_code ec;
    launch.vicinity = std::filesystem::read_symlink("/proc/self/exe", ec).string();
    if (ec) throw UsageError("--bake-launcher: cannot tell where this vicinity executable is");
    launch.scene_source = [&catalog](const std::string& id) {
      const auto s = catalog.find(id);
      if (!s) throw InputError(InputLocation{id, std::nullopt, std::nullopt, "scene"}, "no such scene on this server");
      // The path as the scene was loaded (what the texture file records), not the absolute one;
      // a series' step as the series and its index.
      if (const auto series = catalog.series_of(*s)) {
        LoadOptions options = s->load_options;
        options.timestep.reset();  // serve's --timestep chose the first step shown, not this one
        return SceneSource{series->series().source(), options, s->step->index};
      }
      return SceneSource{s->scene.source(), s->load_options, std::nullopt};
    };
    launch.geometry_hash = [&catalog](const std::string& id) { return catalog.geometry_hash(id); };
    bake = launcher_bake_function(std::move(launch));
  }
  JobRunner runner(jobs, std::move(bake), runner_config);

  net::Server server(catalog, initial, jobs, [&runner] { runner.wake(); }, config);
  std::thread waiter([&server, signals] {
    int received = 0;
    sigwait(&signals, &received);
    server.stop();
  });
  const std::string host = config.host.find(':') != std::string::npos ? "[" + config.host + "]"
                           : config.host == "localhost"                ? "127.0.0.1"
                                                                       : config.host;
  std::printf("vicinity serve: listening on http://%s:%d/\n", host.c_str(), server.port());
  std::fflush(stdout);
  server.run();
  pthread_kill(waiter.native_handle(), SIGTERM);  // if run() ended without a signal; harmless after one
  waiter.join();
  return 0;
}

}  // namespace vicinity
