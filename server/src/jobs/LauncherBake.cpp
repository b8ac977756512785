#include "jobs/LauncherBake.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "base/InputError.h"
#include "jobs/JobParams.h"

extern char** environ;

namespace vicinity {

namespace {

std::string f9(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string d17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string vec(const Vec3d& v, std::string (*format)(double)) { return format(v.x) + "," + format(v.y) + "," + format(v.z); }

// A pipe whose ends close with it.
struct Pipe {
  int fd[2] = {-1, -1};
  Pipe() {
    if (::pipe2(fd, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  }
  ~Pipe() {
    for (int f : fd)
      if (f >= 0) ::close(f);
  }
  Pipe(const Pipe&) = delete;
  Pipe& operator=(const Pipe&) = delete;
  void close_end(int i) {
    if (fd[i] >= 0) ::close(fd[i]);
    fd[i] = -1;
  }
};

// posix_spawn's attribute and file-action objects, destroyed with it.
struct SpawnSetup {
  posix_spawn_file_actions_t actions;
  posix_spawnattr_t attributes;
  SpawnSetup() {
    posix_spawn_file_actions_init(&actions);
    posix_spawnattr_init(&attributes);
  }
  ~SpawnSetup() {
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attributes);
  }
  SpawnSetup(const SpawnSetup&) = delete;
  SpawnSetup& operator=(const SpawnSetup&) = delete;
};

}  // namespace

std::vector<std::string> split_command(const std::string& command) {
  std::vector<std::string> words;
  std::istringstream in(command);
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

std::vector<std::string> bake_arguments(const BakeSettings& s, const Crop& crop, const LoadOptions& options) {
  std::vector<std::string> a = {"--resolution", std::to_string(s.resolution), "--samples", std::to_string(s.samples),
                                "--seed",       std::to_string(s.seed),       "--gamma",   f9(s.gamma)};
  if (s.background.sky) {
    a.insert(a.end(), {"--sky", vec(s.background.up, d17), "--sky-top", f9(s.background.top), "--sky-bottom",
                       f9(s.background.bottom)});
  } else {
    a.insert(a.end(), {"--background", f9(s.background.uniform)});
  }
  if (s.max_distance) a.insert(a.end(), {"--max-distance", f9(*s.max_distance)});
  if (s.adaptive_tolerance > 0)
    a.insert(a.end(), {"--adaptive", f9(s.adaptive_tolerance), "--adaptive-min", std::to_string(s.adaptive_min)});
  if (s.hidden_probe > 0) a.insert(a.end(), {"--hidden-probe", std::to_string(s.hidden_probe)});
  if (s.inside_test == InsideTest::off) a.insert(a.end(), {"--inside", "off"});
  if (s.inside_test == InsideTest::back_faces)
    a.insert(a.end(), {"--inside", "back-faces", "--back-face-fraction", f9(s.back_face_fraction)});
  if (s.light) a.insert(a.end(), {"--light", vec(s.light->direction, d17), "--light-intensity", f9(s.light->intensity)});
  if (crop.box) a.insert(a.end(), {"--crop-box", vec(crop.box->lo, d17) + "," + vec(crop.box->hi, d17)});
  if (crop.attribute && !crop.attribute->labels.empty()) {
    std::string labels;
    for (const std::string& l : crop.attribute->labels) labels += (labels.empty() ? "" : ",") + l;
    a.insert(a.end(), {"--crop-attribute", crop.attribute->name + ":" + labels});
  } else if (crop.attribute) {
    a.insert(a.end(), {"--crop-attribute", crop.attribute->name + ":" + f9(crop.attribute->lo) + ":" + f9(crop.attribute->hi)});
  }
  if (options.format != Format::Auto) a.insert(a.end(), {"--format", std::string(format_name(options.format))});
  if (options.radius) a.insert(a.end(), {"--radius", d17(*options.radius)});
  if (options.timestep) a.insert(a.end(), {"--timestep", std::to_string(*options.timestep)});
  if (options.model) a.insert(a.end(), {"--model", std::to_string(*options.model)});
  if (!options.atom_style.empty()) a.insert(a.end(), {"--atom-style", options.atom_style});
  if (options.unwrap) a.push_back("--unwrap");
  if (!options.radius_table.empty()) a.insert(a.end(), {"--radius-table", options.radius_table});
  if (options.drop_invalid) a.push_back("--drop-invalid");
  if (options.keep_duplicates) a.push_back("--keep-duplicates");
  if (options.max_particles != kMaxParticleLimit) a.insert(a.end(), {"--max-particles", std::to_string(options.max_particles)});
  return a;
}

BakeFunction launcher_bake_function(LauncherConfig config) {
  return [config](const Job& job, BakeProgress& progress, const std::string& output_path) {
    const SceneSource scene = config.scene_source(job.scene);
    if (config.geometry_hash) check_geometry(job, config.geometry_hash(job.scene));
    std::vector<std::string> argv = config.launcher;
    argv.insert(argv.end(), {config.vicinity, "bake"});
    if (!config.launcher.empty()) argv.push_back("--mpi");
    argv.push_back(scene.path);
    if (scene.step) argv.insert(argv.end(), {"--step", std::to_string(*scene.step)});
    const std::vector<std::string> options = bake_arguments(parse_params(job.params), parse_crop(job.crop), scene.options);
    argv.insert(argv.end(), options.begin(), options.end());
    argv.insert(argv.end(), {"-o", output_path, "--quiet", "--progress-lines"});

    Pipe out, err;
    SpawnSetup setup;
    posix_spawn_file_actions_adddup2(&setup.actions, out.fd[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&setup.actions, err.fd[1], STDERR_FILENO);
    posix_spawnattr_setpgroup(&setup.attributes, 0);  // its own group: a cancel reaches every rank mpirun started
    // The server blocks SIGINT/SIGTERM in every thread (it takes them with sigwait): unblock them
    // for the child, or the cancel below could not stop it.
    sigset_t none;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&setup.attributes, &none);
    sigset_t defaults;  // and the server ignores SIGPIPE, which exec would pass on
    sigemptyset(&defaults);
    sigaddset(&defaults, SIGPIPE);
    posix_spawnattr_setsigdefault(&setup.attributes, &defaults);
    posix_spawnattr_setflags(&setup.attributes, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
    std::vector<char*> args;
    for (std::string& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    pid_t pid = 0;
    if (const int e = posix_spawnp(&pid, args[0], &setup.actions, &setup.attributes, args.data(), environ); e != 0)
      throw InputError("cannot start the bake launcher '" + argv[0] + "': " + std::strerror(e));
    out.close_end(1);
    err.close_end(1);

    std::string out_text, err_text;
    bool out_open = true, err_open = true, killed = false;
    while (out_open || err_open) {
      if (progress.cancel.load() && !killed) {
        ::kill(-pid, SIGTERM);
        killed = true;
      }
      pollfd fds[2] = {{out_open ? out.fd[0] : -1, POLLIN, 0}, {err_open ? err.fd[0] : -1, POLLIN, 0}};
      if (::poll(fds, 2, 100) < 0 && errno != EINTR) break;
      char buf[4096];
      for (int i = 0; i < 2; ++i) {
        if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        const ssize_t n = ::read(fds[i].fd, buf, sizeof buf);
        if (n <= 0) {
          (i == 0 ? out_open : err_open) = false;
          continue;
        }
        (i == 0 ? out_text : err_text).append(buf, static_cast<std::size_t>(n));
      }
      // Complete lines of stdout: "progress DONE TOTAL" (the summary lines are ignored).
      for (std::size_t eol; (eol = out_text.find('\n')) != std::string::npos; out_text.erase(0, eol + 1)) {
        unsigned long long done = 0, total = 0;
        if (std::sscanf(out_text.c_str(), "progress %llu %llu", &done, &total) == 2) {
          progress.particles_total = total;
          progress.particles_done = done;
        }
      }
    }
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    BakeResult result;
    if (killed) {
      result.cancelled = true;
      return result;
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      // The last line that says something (vicinity's one-line error; not a launcher's rule of dashes).
      std::string line;
      std::istringstream lines(err_text);
      for (std::string l; std::getline(lines, l);)
        if (std::any_of(l.begin(), l.end(), [](unsigned char c) { return std::isalnum(c); })) line = l;
      throw InputError("the bake launcher failed (" +
                       (WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status))
                                          : "signal " + std::to_string(WTERMSIG(status))) +
                       ")" + (line.empty() ? std::string() : ": " + line));
    }
    return result;
  };
}

}  // namespace vicinity
