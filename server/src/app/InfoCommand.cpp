// vicinity info FILE [--json]: what a file holds: count, bounds, radii, the periodic box, attributes
// (min, max, NaN/Inf counts), exact duplicates, memory, and the notes of what loading decided;
// then its steps (scene/Series.h: index, timestep, count; for a pattern or directory, the files),
// how the list was found (the kept index or a scan, and how long it took) and any problems.
// The figures above the steps are those of one step: the first, or --step K / --timestep T.
#include <cinttypes>
#include <cstdio>
#include <string>

#include "app/Args.h"
#include "app/Commands.h"
#include "app/LoadArgs.h"
#include "scene/Loader.h"
#include "scene/SceneStats.h"
#include "scene/Series.h"

namespace vicinity {

namespace {

std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') { out += '\\'; out += c; }
    else if (static_cast<unsigned char>(c) < 0x20) { char buf[8]; std::snprintf(buf, sizeof buf, "\\u%04x", c); out += buf; }
    else out += c;
  }
  return out + "\"";
}

std::string json_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string json_vec(const Vec3d& v) { return "[" + json_number(v.x) + ", " + json_number(v.y) + ", " + json_number(v.z) + "]"; }

std::string json_stats(const ValueStats& s) {
  return "{\"min\": " + json_number(s.min) + ", \"max\": " + json_number(s.max) + ", \"mean\": " + json_number(s.mean) +
         ", \"finite\": " + std::to_string(s.finite) + ", \"nan\": " + std::to_string(s.nan) + ", \"inf\": " + std::to_string(s.inf) + "}";
}

std::string human_bytes(std::size_t bytes) {
  char buf[32];
  if (bytes < 10 * 1024) std::snprintf(buf, sizeof buf, "%zu B", bytes);
  else if (bytes < 10 * 1024 * 1024) std::snprintf(buf, sizeof buf, "%.1f KiB", static_cast<double>(bytes) / 1024);
  else std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return buf;
}

std::string json_optional_int(const std::optional<std::int64_t>& v) { return v ? std::to_string(*v) : "null"; }

std::string json_series(const SceneSeries& series, std::size_t shown) {
  const SeriesOpenReport& report = series.open_report();
  std::string out = "  \"step\": " + std::to_string(shown) + ",\n  \"steps\": [";
  const std::vector<StepInfo> steps = series.steps();
  const bool files = !series.has_many_steps_in_one_file();
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const StepInfo& s = steps[k];
    out += std::string(k ? "," : "") + "\n    {\"index\": " + std::to_string(k) + ", \"timestep\": " + json_optional_int(s.timestep) +
           ", \"time\": " + (s.time ? json_number(*s.time) : "null") + ", \"count\": " +
           (s.count ? std::to_string(*s.count) : "null") + ", \"line\": " + std::to_string(s.line) + ", \"offset\": " +
           std::to_string(s.offset) + (files ? ", \"file\": " + json_string(series.file_of(s)) : "") + "}";
  }
  out += steps.empty() ? "],\n" : "\n  ],\n";
  out += "  \"series\": {\"source\": " + json_string(series.source()) + ", \"one_file\": " +
         (series.has_many_steps_in_one_file() ? "true" : "false") + ", \"index\": {\"from_index\": " +
         (report.from_index ? "true" : "false") + ", \"seconds\": " + json_number(report.seconds) + ", \"path\": " +
         (report.index_path.empty() ? "null" : json_string(report.index_path)) + ", \"note\": " + json_string(report.note) +
         "}, \"problems\": [";
  const std::vector<std::string> problems = series.problems();
  for (std::size_t i = 0; i < problems.size(); ++i) out += std::string(i ? ", " : "") + json_string(problems[i]);
  return out + "]},\n";
}

void print_json(const Scene& scene, const SceneStats& stats, const SceneSeries& series, std::size_t shown) {
  std::string out = "{\n";
  out += "  \"source\": " + json_string(scene.source()) + ",\n";
  out += "  \"format\": " + json_string(scene.format()) + ",\n";
  out += "  \"count\": " + std::to_string(scene.size()) + ",\n";
  out += "  \"duplicates\": {\"count\": " + std::to_string(scene.duplicates().size()) +
         ", \"traced\": " + (scene.keeps_duplicates() ? "true" : "false") + "},\n";
  out += "  \"bounds\": {\"lo\": " + json_vec(scene.bounds().lo) + ", \"hi\": " + json_vec(scene.bounds().hi) + "},\n";
  out += "  \"origin\": " + json_vec(scene.origin()) + ",\n";
  out += "  \"radius\": {\"per_particle\": " + std::string(scene.has_per_particle_radius() ? "true" : "false") +
         ", \"stats\": " + json_stats(stats.radius) + "},\n";
  out += "  \"attributes\": [";
  for (std::size_t i = 0; i < stats.attributes.size(); ++i) {
    out += std::string(i ? ", " : "") + "{\"name\": " + json_string(stats.attributes[i].first) + ", \"stats\": " +
           json_stats(stats.attributes[i].second);
    const Attribute* attribute = scene.find_attribute(stats.attributes[i].first);
    if (attribute && attribute->categorical()) {
      out += ", \"labels\": [";
      for (std::size_t k = 0; k < attribute->labels.size(); ++k) out += std::string(k ? ", " : "") + json_string(attribute->labels[k]);
      out += "]";
    }
    out += "}";
  }
  out += "],\n";
  if (const auto& box = scene.box())
    out += "  \"box\": {\"origin\": " + json_vec(box->origin) + ", \"a\": " + json_vec(box->a) + ", \"b\": " + json_vec(box->b) +
           ", \"c\": " + json_vec(box->c) + "},\n";
  else
    out += "  \"box\": null,\n";
  const std::string warning = radius_warning(stats.overlaps);
  out += "  \"overlaps\": {\"median\": " + std::to_string(stats.overlaps.median) + ", \"sampled\": " +
         std::to_string(stats.overlaps.sampled) + ", \"radius_warning\": " + (warning.empty() ? "null" : json_string(warning)) + "},\n";
  out += "  \"memory_bytes\": " + std::to_string(scene.memory_bytes()) + ",\n";
  out += json_series(series, shown);
  out += "  \"notes\": [";
  for (std::size_t i = 0; i < scene.notes().size(); ++i) out += std::string(i ? ", " : "") + json_string(scene.notes()[i]);
  out += "]\n}\n";
  std::fputs(out.c_str(), stdout);
}

void print_steps(const SceneSeries& series, std::size_t shown) {
  const SeriesOpenReport& report = series.open_report();
  const std::vector<StepInfo> steps = series.steps();
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.3g s", report.seconds);
  const std::string how = report.from_index ? "listed from the index " + report.index_path + " in " + seconds
                                            : "indexed in " + std::string(seconds) +
                                                  (report.index_path.empty() ? "" : ", kept in " + report.index_path);
  std::printf("steps       %zu (%s; shown above: step %zu)\n", steps.size(), how.c_str(), shown);
  if (!report.from_index && !report.note.empty() && report.note != "no index yet") std::printf("index       %s\n", report.note.c_str());
  const bool files = !series.has_many_steps_in_one_file();
  std::printf("  %6s %14s %12s%s\n", "step", "timestep", "particles", files ? "  file" : "");
  // A long series: its first and last steps (vicinity info --json lists all).
  const std::size_t head = steps.size() > 40 ? 20 : steps.size();
  for (std::size_t k = 0; k < steps.size(); ++k) {
    if (k == head && k + 10 < steps.size()) {
      std::printf("  %6s (%zu more)\n", "...", steps.size() - head - 10);
      k = steps.size() - 10;
    }
    const StepInfo& s = steps[k];
    const std::string timestep = s.timestep ? std::to_string(*s.timestep) : "-";
    const std::string count = s.count ? std::to_string(*s.count) : "?";
    std::printf("  %6zu %14s %12s%s%s\n", k, timestep.c_str(), count.c_str(), files ? "  " : "", files ? series.file_of(s).c_str() : "");
  }
  for (const std::string& problem : series.problems()) std::printf("problem     %s\n", problem.c_str());
}

void print_text(const Scene& scene, const SceneStats& stats) {
  const Bounds3d& b = scene.bounds();
  const Vec3d e = b.extent();
  std::printf("file        %s (%s)\n", scene.source().c_str(), scene.format().c_str());
  std::printf("particles   %zu\n", scene.size());
  if (!scene.duplicates().empty())
    std::printf("duplicates  %zu (the same centre and radius as an earlier particle; %s)\n", scene.duplicates().size(),
                scene.keeps_duplicates() ? "traced like the others" : "traced and baked once, --keep-duplicates to trace them");
  std::printf("bounds      [%.9g, %.9g, %.9g] .. [%.9g, %.9g, %.9g]\n", b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z);
  std::printf("extent      %.9g x %.9g x %.9g\n", e.x, e.y, e.z);
  if (scene.has_per_particle_radius())
    std::printf("radius      per particle: min %.6g, max %.6g, mean %.6g\n", stats.radius.min, stats.radius.max, stats.radius.mean);
  else
    std::printf("radius      %.6g for every particle\n", static_cast<double>(scene.global_radius()));
  if (const auto& box = scene.box())
    std::printf("box         origin [%.9g, %.9g, %.9g], a [%.9g, %.9g, %.9g], b [%.9g, %.9g, %.9g], c [%.9g, %.9g, %.9g]\n",
                box->origin.x, box->origin.y, box->origin.z, box->a.x, box->a.y, box->a.z, box->b.x, box->b.y, box->b.z,
                box->c.x, box->c.y, box->c.z);
  std::printf("attributes  %zu\n", stats.attributes.size());
  for (const auto& [name, s] : stats.attributes) {
    const Attribute* attribute = scene.find_attribute(name);
    if (attribute && attribute->categorical()) {
      std::string labels;
      for (std::size_t k = 0; k < attribute->labels.size() && k < 24; ++k) labels += (k ? ", " : "") + attribute->labels[k];
      if (attribute->labels.size() > 24) labels += ", ...";
      std::printf("  %-16s categorical, %zu labels: %s\n", name.c_str(), attribute->labels.size(), labels.c_str());
      continue;
    }
    std::printf("  %-16s min %-12.6g max %-12.6g mean %-12.6g", name.c_str(), s.min, s.max, s.mean);
    if (s.nan || s.inf) std::printf(" NaN %" PRIu64 " Inf %" PRIu64, s.nan, s.inf);
    if (s.finite == 0) std::printf(" (no finite values)");
    else if (s.min == s.max) std::printf(" (constant)");
    std::printf("\n");
  }
  std::printf("memory      %s (%.1f bytes per particle)\n", human_bytes(scene.memory_bytes()).c_str(),
              static_cast<double>(scene.memory_bytes()) / static_cast<double>(scene.size()));
  for (const std::string& note : scene.notes()) std::printf("note        %s\n", note.c_str());
  if (const std::string warning = radius_warning(stats.overlaps); !warning.empty()) std::printf("warning     %s\n", warning.c_str());
}

}  // namespace

int run_info(int argc, char** argv) {
  std::vector<OptionSpec> specs = load_option_specs();
  specs.push_back(step_option_spec());
  specs.push_back({"json", false, "print JSON instead of text"});
  const Args args("info", specs, argc, argv, 2);
  if (args.positionals().size() != 1) throw UsageError("usage: vicinity info FILE|PATTERN|DIR [options]\n" + Args::help_text(specs));
  const std::string& source = args.positionals()[0];
  const LoadOptions options = load_options_from(args);
  // A single file without --step loads as it always has (its --timestep error lists the timesteps).
  std::optional<Scene> single;
  if (!args.integer("step") && !names_numbered_series(source)) single.emplace(load_scene(source, options));
  SeriesOptions series_options;
  series_options.load = options;
  const SceneSeries series(source, series_options);
  std::size_t shown = 0;
  if (single) shown = options.timestep ? series.find_timestep(*options.timestep).value_or(0) : 0;
  else shown = chosen_step(series, args);
  const Scene scene = single ? std::move(*single) : series.load_step(shown).scene;
  const SceneStats stats = compute_stats(scene);
  if (args.flag("json")) {
    print_json(scene, stats, series, shown);
  } else {
    print_text(scene, stats);
    print_steps(series, shown);
  }
  return 0;
}

}  // namespace vicinity
