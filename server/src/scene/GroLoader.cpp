// GROMACS .gro: per frame a title line ("... t= 10.0 step= 5000"), the atom count, one
// fixed-column line per atom (residue number 5, residue name 5, atom name 5, atom number 5, then
// x y z and optionally vx vy vz, each as wide as the distance between the decimal points of x and
// y: 8 for GROMACS's default %8.3f) and a box line (3 or 9 numbers, nm). Positions stay in nm, as
// in the file. Attributes: resid, resname and name (categorical), element (categorical, guessed
// from the atom name) and vx vy vz (nm/ps) when the file has velocities. Radii are the guessed
// elements' van der Waals radii in nm. Multi-frame files: the first frame, or --model K
// (1-based), or --timestep N (the frame whose title says step= N); frames before it are skipped
// line by line without parsing.
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "base/InputError.h"
#include "scene/ElementRadii.h"
#include "scene/RadiusTable.h"
#include "scene/Fields.h"
#include "scene/FileReader.h"
#include "scene/FormatLoaders.h"
#include "scene/SceneBuilder.h"

namespace vicinity {

namespace {

constexpr std::size_t kNumbersStart = 20;  // after resnr, resname, name, atomnr (5 columns each)

// "step= 5000" in a title line, as GROMACS writes it.
std::optional<std::int64_t> title_step(std::string_view title) {
  const std::size_t at = title.find("step=");
  if (at == std::string_view::npos) return std::nullopt;
  std::string_view rest = trim(title.substr(at + 5));
  rest = rest.substr(0, rest.find_first_of(" \t"));
  std::int64_t step = 0;
  if (!parse_integer(rest, step)) return std::nullopt;
  return step;
}

// Length without trailing blanks (leading ones belong to the right-aligned residue number).
std::size_t right_trimmed_size(std::string_view line) {
  std::size_t n = line.size();
  while (n > 0 && (line[n - 1] == ' ' || line[n - 1] == '\t' || line[n - 1] == '\r')) --n;
  return n;
}

class GroReader {
 public:
  GroReader(const std::string& path, const LoadOptions& options) : path_(path), options_(options), reader_(path) {}

  Scene load() {
    if (options_.model && *options_.model < 1) throw InputError("--model counts from 1, got " + std::to_string(*options_.model));
    std::string_view line;
    for (std::int64_t frame = 1;; ++frame) {
      if (!reader_.next(line)) break;
      const std::optional<std::int64_t> step = title_step(line);
      const std::string title(trim(line));
      if (!reader_.next(line)) throw InputError(where("count"), "file ends after the title line of frame " + std::to_string(frame));
      std::int64_t count = 0;
      if (!parse_integer(line, count) || count < 0)
        throw InputError(where("count"), "the second line of a .gro frame must be the atom count, found " + quoted_field(line));
      frames_.push_back(step ? "step " + std::to_string(*step) : "frame " + std::to_string(frame));
      const bool wanted = options_.model ? *options_.model == frame : options_.timestep ? step == *options_.timestep : true;
      if (wanted) return read_frame(static_cast<std::uint64_t>(count), frame, step, title);
      const std::uint64_t lines = static_cast<std::uint64_t>(count) + 1;  // the atoms and the box line
      if (reader_.skip(lines) != lines)
        throw InputError(where(), "file ends inside frame " + std::to_string(frame) + " (" + std::to_string(count) + " atoms declared)");
    }
    if (frames_.empty()) throw InputError(path_ + ": empty file");
    std::string list;
    for (std::size_t i = 0; i < frames_.size() && i < 20; ++i) list += (i ? ", " : "") + frames_[i];
    if (frames_.size() > 20) list += ", ... (" + std::to_string(frames_.size()) + " in all)";
    if (options_.model)
      throw InputError(path_ + ": no model " + std::to_string(*options_.model) + "; the file has " +
                       std::to_string(frames_.size()) + " frame(s)");
    throw InputError(path_ + ": no frame with step= " + std::to_string(*options_.timestep) + "; the file has " + list);
  }

 private:
  InputLocation where(std::string field = {}) const { return InputLocation::at_line(path_, reader_.line_number(), std::move(field)); }

  // The width of each number: the distance between the decimal points of x and y.
  std::size_t number_width(std::string_view line) const {
    const std::size_t first = line.find('.', kNumbersStart);
    const std::size_t second = first == std::string_view::npos ? first : line.find('.', first + 1);
    if (second == std::string_view::npos || second - first < 4 || second - first > 24)
      throw InputError(where("x"), "expected fixed-width x y z from column 21 (as '%8.3f'), found " + quoted_field(line));
    return second - first;
  }

  Scene read_frame(std::uint64_t count, std::int64_t frame, std::optional<std::int64_t> step, const std::string& title) {
    if (count == 0) throw InputError(path_ + ": no particles (frame " + std::to_string(frame) + " has 0 atoms)");
    std::string_view line;
    if (!reader_.next(line)) throw truncated(0, count);
    const std::size_t w = number_width(line);
    const bool velocities = right_trimmed_size(line) > kNumbersStart + 3 * w;
    const bool guess_radii = !options_.radius;
    const RadiusTable table = options_.radius_table.empty() ? RadiusTable() : RadiusTable::load(options_.radius_table);

    ColumnLayout layout;
    layout.has_radius = guess_radii;  // unless an element lacks a radius: see the end
    layout.radius_field = "name";
    layout.attribute_names = {"resid", "resname", "name", "element"};
    layout.categorical = {false, true, true, true};
    if (velocities) {
      layout.attribute_names.insert(layout.attribute_names.end(), {"vx", "vy", "vz"});
      layout.categorical.insert(layout.categorical.end(), 3, false);
    }
    std::vector<float> attributes(layout.attribute_names.size());
    SceneBuilder builder(path_, std::string("gro (frame ") + std::to_string(frame) + ")", options_, layout);
    builder.declare_count(count, reader_.file_size() / 21, RecordRef::line(reader_.line_number()));
    builder.add_note((step ? "step " + std::to_string(*step) + ", " : std::string()) + "frame " + std::to_string(frame) +
                     ((options_.model || options_.timestep) ? "" : " (the first; --model K or --timestep N loads another)") +
                     ": " + quoted_field(title));
    builder.add_note("positions in nm, as in the file");

    std::string missing_radius;
    for (std::uint64_t i = 0; i < count; ++i) {
      if (i > 0 && !reader_.next(line)) throw truncated(i, count);
      const std::size_t needed = kNumbersStart + (velocities ? 6 : 3) * w;
      if (right_trimmed_size(line) < needed)
        throw InputError(where(), "expected " + std::string(velocities ? "positions and velocities" : "positions") +
                                      " up to column " + std::to_string(needed) + ", the line has " +
                                      std::to_string(line.size()) + " characters");
      const auto field = [&](std::size_t start, std::size_t width) {
        return start >= line.size() ? std::string_view() : line.substr(start, width);
      };
      std::int64_t resid = 0;
      if (!parse_integer(field(0, 5), resid)) throw InputError(where("resid"), "not an integer: " + quoted_field(field(0, 5)));
      const std::string_view resname = trim(field(5, 5)), name = trim(field(10, 5));
      double v[6] = {0, 0, 0, 0, 0, 0};
      static constexpr const char* kNames[] = {"x", "y", "z", "vx", "vy", "vz"};
      for (std::size_t k = 0; k < (velocities ? 6u : 3u); ++k) {
        const std::string_view f = field(kNumbersStart + k * w, w);
        if (!parse_number(f, v[k])) throw InputError(where(kNames[k]), "not a number: " + quoted_field(f));
      }
      const RecordRef ref = RecordRef::line(reader_.line_number());
      const std::string element = guess_element_from_atom_name(name, resname);
      attributes[0] = static_cast<float>(resid);
      attributes[1] = builder.label(1, resname, ref);
      attributes[2] = builder.label(2, name, ref);
      attributes[3] = builder.label(3, element, ref);
      for (std::size_t k = 0; velocities && k < 3; ++k) attributes[4 + k] = static_cast<float>(v[3 + k]);
      double r = 1.0;  // a placeholder when this atom has no known radius (see below)
      if (guess_radii) {
        const std::optional<double> given = table.empty() ? std::nullopt : table.find(element);
        const std::optional<double> vdw = given ? std::nullopt : van_der_waals_radius(element);
        if (given) r = *given;  // in the file's unit, nm
        else if (vdw) r = *vdw * 0.1;  // Angstrom to nm
        else if (missing_radius.empty()) missing_radius = quoted_field(name) + " (residue " + quoted_field(resname) + ", line " +
                                                          std::to_string(reader_.line_number()) + ")";
      }
      builder.add(v, r, attributes.data(), ref);
    }
    if (!reader_.next(line)) throw InputError(where("box"), "file ends before the box line of frame " + std::to_string(frame));
    std::vector<std::string_view> tok;
    split_fields(line, ' ', tok);
    double b[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    if (tok.size() != 3 && tok.size() != 9)
      throw InputError(where("box"), "expected 3 or 9 box numbers (nm), found " + quoted_field(line));
    for (std::size_t k = 0; k < tok.size(); ++k)
      if (!parse_number(tok[k], b[k]) || !std::isfinite(b[k])) throw InputError(where("box"), "not a number: " + quoted_field(tok[k]));
    // GROMACS's order: v1(x) v2(y) v3(z) v1(y) v1(z) v2(x) v2(z) v3(x) v3(y).
    const SimulationBox box{{0, 0, 0}, {b[0], b[3], b[4]}, {b[5], b[1], b[6]}, {b[7], b[8], b[2]}};
    if (b[0] != 0 || b[1] != 0 || b[2] != 0) builder.set_box(box);
    if (guess_radii && !missing_radius.empty()) {
      // Every radius was a guess or the placeholder: rather than mix them, estimate one for all.
      builder.add_note("no van der Waals radius for the element guessed from atom " + missing_radius +
                       ": one radius estimated for every atom (give one with --radius)");
      return std::move(builder).finish_estimating_radius();
    }
    if (guess_radii)
      builder.add_note((table.empty() ? std::string() : "radii from " + table.path() + ", else ") +
                       "the van der Waals radius of the element guessed from each atom name (Bondi 1964, Mantina 2009), in nm");
    return std::move(builder).finish();
  }

  InputError truncated(std::uint64_t read, std::uint64_t count) const {
    return InputError(InputLocation::at_line(path_, reader_.line_number() + 1),
                      "file ends after " + std::to_string(read) + " of the " + std::to_string(count) + " atoms of the frame");
  }

  const std::string& path_;
  const LoadOptions& options_;
  LineReader reader_;
  std::vector<std::string> frames_;
};

}  // namespace

Scene load_gro(const std::string& path, const LoadOptions& options) { return GroReader(path, options).load(); }

}  // namespace vicinity
