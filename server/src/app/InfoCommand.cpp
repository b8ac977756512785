// vicinity info FILE [--json]: what a file holds: count, bounds, radii, the periodic box, attributes
// (min, max, NaN/Inf counts), exact duplicates, memory, and the notes of what loading decided.
#include <cinttypes>
#include <cstdio>
#include <string>

#include "app/Args.h"
#include "app/Commands.h"
#include "app/LoadArgs.h"
#include "scene/Loader.h"
#include "scene/SceneStats.h"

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

void print_json(const Scene& scene, const SceneStats& stats) {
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
  out += "  \"notes\": [";
  for (std::size_t i = 0; i < scene.notes().size(); ++i) out += std::string(i ? ", " : "") + json_string(scene.notes()[i]);
  out += "]\n}\n";
  std::fputs(out.c_str(), stdout);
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
  specs.push_back({"json", false, "print JSON instead of text"});
  const Args args("info", specs, argc, argv, 2);
  if (args.positionals().size() != 1) throw UsageError("usage: vicinity info FILE [options]\n" + Args::help_text(specs));
  const Scene scene = load_scene(args.positionals()[0], load_options_from(args));
  const SceneStats stats = compute_stats(scene);
  if (args.flag("json")) print_json(scene, stats);
  else print_text(scene, stats);
  return 0;
}

}  // namespace vicinity
