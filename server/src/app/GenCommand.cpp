// vicinity gen KIND -n N -o FILE.ply|FILE.csv: writes a synthetic scene (scene/Generators.h).
// With --steps N (or -o FILE.lammpstrj) a series: the scene moved by a swirl, one LAMMPS dump of N
// steps, or numbered files when -o holds '*' or '%d' (scene/SeriesGenerator.h).
#include <cstdio>

#include "app/Args.h"
#include "app/Commands.h"
#include "scene/Generators.h"
#include "scene/SceneWriter.h"
#include "scene/SeriesGenerator.h"

namespace vicinity {

namespace {
const std::vector<OptionSpec> kGenOptions = {
    {"n", true, "number of particles (cylinder and fireball: about N; default 100000)"},
    {"o", true, "output file, .ply or .csv (required); with --steps: FILE.lammpstrj, or numbered files 'frame_*.ply' / 'frame_%05d.lammpstrj'"},
    {"steps", true, "write N steps of the scene moved by a swirl (a series: one LAMMPS dump with ids, or numbered files; timestep 100 per step)"},
    {"radius", true, "particle radius (default: touching for lattices, 0.004 random, 1 sphere/pair)"},
    {"distance", true, "pair / overlap: distance between the two centres"},
    {"seed", true, "random seed (default 1)"},
    {"offset", true, "X,Y,Z added to every position"},
    {"ply-encoding", true, "binary_little_endian (default) | binary_big_endian | ascii"},
};
}  // namespace

int run_gen(int argc, char** argv) {
  const Args args("gen", kGenOptions, argc, argv, 2);
  if (args.positionals().size() != 1)
    throw UsageError("usage: vicinity gen KIND -n N -o FILE.ply [--steps N]   (KIND: " + std::string(kGeneratorNames) + ")\n" +
                     Args::help_text(kGenOptions));
  const auto kind = generator_from_name(args.positionals()[0]);
  if (!kind) throw UsageError("unknown generator '" + args.positionals()[0] + "'; choose one of " + std::string(kGeneratorNames));
  const auto out = args.value("o");
  if (!out) throw UsageError("vicinity gen needs -o FILE.ply or -o FILE.csv (with --steps: -o FILE.lammpstrj or -o 'frame_*.ply')");

  GeneratorParams params;
  if (const auto n = args.integer("n")) {
    if (*n < 1) throw UsageError("-n must be at least 1");
    params.count = static_cast<std::uint64_t>(*n);
  }
  params.radius = args.number("radius");
  params.distance = args.number("distance");
  if (const auto s = args.integer("seed")) params.seed = static_cast<std::uint64_t>(*s);
  if (const auto o = args.vector("offset")) params.offset = *o;

  const Scene scene = generate(*kind, params);
  const std::optional<std::int64_t> steps = args.integer("steps");
  if (steps && *steps < 1) throw UsageError("--steps must be at least 1");
  const bool dump = out->ends_with(".lammpstrj") || out->ends_with(".dump");
  if (steps || dump || !numbered_names(*out, 1).empty()) {
    const std::vector<std::string> files = write_series(scene, static_cast<std::uint64_t>(steps.value_or(1)), *out);
    std::printf("wrote %lld steps of %zu particles to %s\n", static_cast<long long>(steps.value_or(1)), scene.size(),
                files.size() == 1 ? files.front().c_str() : (std::to_string(files.size()) + " files, " + files.front() + " ...").c_str());
    return 0;
  }
  const std::string encoding = args.value("ply-encoding").value_or("binary_little_endian");
  if (out->size() >= 4 && out->compare(out->size() - 4, 4, ".ply") == 0) {
    PlyEncoding e = PlyEncoding::BinaryLittleEndian;
    if (encoding == "ascii") e = PlyEncoding::Ascii;
    else if (encoding == "binary_big_endian") e = PlyEncoding::BinaryBigEndian;
    else if (encoding != "binary_little_endian") throw UsageError("unknown --ply-encoding '" + encoding + "'");
    write_ply(scene, *out, e);
  } else {
    write_scene(scene, *out);
  }
  std::printf("wrote %zu particles to %s\n", scene.size(), out->c_str());
  return 0;
}

}  // namespace vicinity
