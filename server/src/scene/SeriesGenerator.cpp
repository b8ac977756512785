#include "scene/SeriesGenerator.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "base/AtomicFile.h"
#include "base/InputError.h"
#include "scene/SceneBuilder.h"
#include "scene/SceneWriter.h"

namespace vicinity {

namespace {

void append_float(std::string& out, float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

Scene flow_step(const Scene& base, std::uint64_t step) {
  const Vec3d centre = (base.bounds().lo + base.bounds().hi) * 0.5;
  const Vec3d half = (base.bounds().hi - base.bounds().lo) * 0.5;
  const double reach = std::max({half.x, half.y, 1e-12});  // radial scale of the swirl
  const double height = std::max(half.z, 1e-12);
  const double s = static_cast<double>(step);
  ColumnLayout layout;
  layout.has_radius = true;
  for (const Attribute& a : base.attributes()) layout.attribute_names.push_back(a.name);
  SceneBuilder builder(base.source() + " --steps (step " + std::to_string(step) + ")", "generated", LoadOptions{}, std::move(layout));
  std::vector<float> attributes(base.attributes().size());
  for (std::size_t i = 0; i < base.size(); ++i) {
    const Vec3d d = base.position(i) - centre;
    const double r = std::sqrt(d.x * d.x + d.y * d.y) / reach;  // 0 on the axis, ~1 at the rim
    const double h = d.z / height;                               // -1 .. 1
    // About 1 degree per step at the rim's bottom, 3 near the axis's top: a shear of ~2 degrees
    // per step between the axis and the rim.
    const double angle = s * 0.035 * (1.0 - 0.5 * std::min(r, 1.0)) * (1.25 + 0.5 * h);
    const double c = std::cos(angle), sn = std::sin(angle);
    const double sway = 0.02 * height * std::sin(0.15 * s + 3.0 * r) * (1.0 - h * h);
    const double p[3] = {centre.x + c * d.x - sn * d.y, centre.y + sn * d.x + c * d.y, centre.z + d.z + sway};
    for (std::size_t a = 0; a < attributes.size(); ++a) attributes[a] = base.attributes()[a].values[i];
    builder.add(p, base.radius(i), attributes.data(), RecordRef::line(i + 1));
  }
  return std::move(builder).finish();
}

void append_dump_block(const Scene& scene, std::int64_t timestep, std::string& out) {
  const Bounds3d& b = scene.bounds();
  char head[256];
  std::snprintf(head, sizeof head, "ITEM: TIMESTEP\n%lld\nITEM: NUMBER OF ATOMS\n%zu\nITEM: BOX BOUNDS pp pp pp\n%.9g %.9g\n%.9g %.9g\n%.9g %.9g\n",
                static_cast<long long>(timestep), scene.size(), b.lo.x, b.hi.x, b.lo.y, b.hi.y, b.lo.z, b.hi.z);
  out += head;
  out += "ITEM: ATOMS id x y z radius";
  for (const Attribute& a : scene.attributes()) out += " " + a.name;
  out += "\n";
  char id[24];
  for (std::size_t i = 0; i < scene.size(); ++i) {
    const auto r = std::to_chars(id, id + sizeof id, i + 1);
    out.append(id, r.ptr);
    const Vec3d p = scene.position(i);
    for (double v : {p.x, p.y, p.z}) {
      out += ' ';
      append_float(out, static_cast<float>(v));
    }
    out += ' ';
    append_float(out, scene.radius(i));
    for (const Attribute& a : scene.attributes()) {
      out += ' ';
      append_float(out, a.values[i]);
    }
    out += '\n';
  }
}

std::vector<std::string> numbered_names(const std::string& pattern, std::uint64_t steps) {
  const std::string name = std::filesystem::path(pattern).filename().string();
  const bool star = name.find('*') != std::string::npos, printf_style = name.find('%') != std::string::npos;
  if (!star && !printf_style) return {};
  if (star && printf_style) throw InputError(pattern + ": a numbered output names its number once, with '*' or '%d'");
  const std::int64_t last = static_cast<std::int64_t>(steps - 1) * kGeneratedTimestepStride;
  const int width = static_cast<int>(std::to_string(last).size());
  std::vector<std::string> names;
  for (std::uint64_t s = 0; s < steps; ++s) {
    const long long timestep = static_cast<long long>(s) * kGeneratedTimestepStride;
    char number[32];
    std::string out = pattern;
    if (star) {
      std::snprintf(number, sizeof number, "%0*lld", width, timestep);
      out.replace(out.rfind('*'), 1, number);
    } else {
      const std::size_t at = out.rfind('%');
      const std::size_t d = out.find('d', at);
      const std::string spec = d == std::string::npos ? "" : out.substr(at + 1, d - at - 1);
      if (d == std::string::npos || spec.find_first_not_of("0123456789") != std::string::npos)
        throw InputError(pattern + ": the number goes in as %d or %0Nd (e.g. frame_%05d.ply)");
      std::snprintf(number, sizeof number, ("%" + spec + "lld").c_str(), timestep);
      out.replace(at, d - at + 1, number);
    }
    names.push_back(out);
  }
  return names;
}

std::vector<std::string> write_series(const Scene& base, std::uint64_t steps, const std::string& output) {
  if (steps == 0) throw InputError("--steps must be at least 1");
  const std::vector<std::string> names = numbered_names(output, steps);
  std::string block;
  if (names.empty()) {
    AtomicFile file(output);
    for (std::uint64_t s = 0; s < steps; ++s) {
      block.clear();
      append_dump_block(flow_step(base, s), static_cast<std::int64_t>(s) * kGeneratedTimestepStride, block);
      file.write(block);
    }
    file.commit();
    return {output};
  }
  for (std::uint64_t s = 0; s < steps; ++s) {
    const Scene scene = flow_step(base, s);
    if (ends_with(names[s], ".ply") || ends_with(names[s], ".csv")) {
      write_scene(scene, names[s]);
      continue;
    }
    block.clear();
    append_dump_block(scene, static_cast<std::int64_t>(s) * kGeneratedTimestepStride, block);
    AtomicFile file(names[s]);
    file.write(block);
    file.commit();
  }
  return names;
}

}  // namespace vicinity
