// LAMMPS text dump ("dump atom" / "dump custom"): one block per timestep of
//   ITEM: TIMESTEP / ITEM: NUMBER OF ATOMS / ITEM: BOX BOUNDS ... / ITEM: ATOMS <columns>.
// Positions come from the first complete set of x y z, xu yu zu (unwrapped), xs ys zs or
// xsu ysu zsu (scaled by the box, orthogonal or triclinic); the other coordinate sets are not
// loaded. radius or diameter is optional; every other column (id, type, vx, c_pe, ...) becomes an
// attribute. The first timestep is loaded unless options.timestep names the ITEM: TIMESTEP value
// of another; blocks before it are skipped line by line without parsing. options.step_start (a
// step of a series, scene/Series.h) starts reading at that block's first byte instead.
#include <array>
#include <cmath>
#include <optional>

#include "base/InputError.h"
#include "scene/ColumnNames.h"
#include "scene/Fields.h"
#include "scene/FileReader.h"
#include "scene/FormatLoaders.h"
#include "scene/SceneBuilder.h"

namespace vicinity {

namespace {

struct Box {
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  double xy = 0, xz = 0, yz = 0;  // triclinic tilt factors
  bool present = false;
};

struct CoordinateSet {
  std::array<const char*, 3> names;
  bool scaled;
  const char* description;
};
constexpr CoordinateSet kCoordinateSets[] = {{{"x", "y", "z"}, false, "x y z"},
                                             {{"xu", "yu", "zu"}, false, "xu yu zu (unwrapped)"},
                                             {{"xs", "ys", "zs"}, true, "xs ys zs (scaled by the box)"},
                                             {{"xsu", "ysu", "zsu"}, true, "xsu ysu zsu (scaled, unwrapped)"}};

bool starts_with(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

class DumpReader {
 public:
  DumpReader(const std::string& path, const LoadOptions& options)
      : path_(path), options_(options), reader_(path, options.step_start ? options.step_start->offset : 0) {
    if (options.step_start) reader_.continue_line_numbers_after(options.step_start->line_before);
  }

  Scene load() {
    std::string_view line;
    bool have_line = reader_.next(line);
    while (have_line) {
      if (trim(line).empty()) { have_line = reader_.next(line); continue; }
      if (!starts_with(trim(line), "ITEM:"))
        throw InputError(where(), "expected an 'ITEM:' line, found " + quoted_field(line));
      const std::string item(trim(trim(line).substr(5)));
      if (item == "TIMESTEP") {
        timestep_ = read_integer("TIMESTEP");
        atoms_.reset();
        box_ = Box{};
      } else if (starts_with(item, "NUMBER OF ATOMS")) {
        const std::int64_t n = read_integer("NUMBER OF ATOMS");
        if (n < 0) throw InputError(where("NUMBER OF ATOMS"), "negative atom count");
        atoms_ = static_cast<std::uint64_t>(n);
      } else if (starts_with(item, "BOX BOUNDS")) {
        read_box(item);
      } else if (starts_with(item, "ATOMS")) {
        if (!timestep_ || !atoms_)
          throw InputError(where("ATOMS"), "ITEM: ATOMS before ITEM: TIMESTEP and ITEM: NUMBER OF ATOMS");
        timesteps_seen_.push_back(*timestep_);
        if (!options_.timestep || *options_.timestep == *timestep_) return read_atoms(item);
        if (reader_.skip(*atoms_) != *atoms_) throw truncated_block();
        timestep_.reset();
      } else {
        // Other items (TIME, UNITS, ...): skip their lines up to the next ITEM.
        while ((have_line = reader_.next(line)) && !starts_with(trim(line), "ITEM:")) {}
        continue;
      }
      have_line = reader_.next(line);
    }
    if (timesteps_seen_.empty()) throw InputError(path_ + ": no 'ITEM: TIMESTEP' block (is this a LAMMPS text dump?)");
    std::string list;
    for (std::size_t i = 0; i < timesteps_seen_.size() && i < 20; ++i) list += (i ? ", " : "") + std::to_string(timesteps_seen_[i]);
    if (timesteps_seen_.size() > 20) list += ", ... (" + std::to_string(timesteps_seen_.size()) + " in all)";
    throw InputError(path_ + ": no timestep " + std::to_string(*options_.timestep) + "; the file has timesteps " + list);
  }

 private:
  InputLocation where(std::string field = {}) const { return InputLocation::at_line(path_, reader_.line_number(), std::move(field)); }

  InputError truncated_block() const {
    return InputError(where("ATOMS"), "file ends inside the atoms of timestep " + std::to_string(*timestep_) + " (" +
                                          std::to_string(*atoms_) + " declared)");
  }

  std::int64_t read_integer(const char* item) {
    std::string_view line;
    std::int64_t value = 0;
    if (!reader_.next(line)) throw InputError(where(item), "file ends after ITEM: " + std::string(item));
    if (!parse_integer(line, value)) throw InputError(where(item), "expected an integer, found " + quoted_field(line));
    return value;
  }

  void read_box(const std::string& item) {
    const bool triclinic = item.find("xy") != std::string::npos;
    std::vector<std::string_view> tok;
    std::string_view line;
    for (int axis = 0; axis < 3; ++axis) {
      if (!reader_.next(line)) throw InputError(where("BOX BOUNDS"), "file ends inside BOX BOUNDS");
      split_fields(line, ' ', tok);
      double v[3] = {0, 0, 0};
      const std::size_t want = triclinic ? 3 : 2;
      if (tok.size() != want || !parse_number(tok[0], v[0]) || !parse_number(tok[1], v[1]) ||
          (triclinic && !parse_number(tok[2], v[2])))
        throw InputError(where("BOX BOUNDS"), "expected " + std::to_string(want) + " numbers, found " + quoted_field(line));
      box_.lo[axis] = v[0];
      box_.hi[axis] = v[1];
      if (triclinic) (axis == 0 ? box_.xy : axis == 1 ? box_.xz : box_.yz) = v[2];
    }
    if (triclinic) {  // the file gives the bounding box of the tilted cell; recover the cell
      box_.lo[0] -= std::min({0.0, box_.xy, box_.xz, box_.xy + box_.xz});
      box_.hi[0] -= std::max({0.0, box_.xy, box_.xz, box_.xy + box_.xz});
      box_.lo[1] -= std::min(0.0, box_.yz);
      box_.hi[1] -= std::max(0.0, box_.yz);
    }
    box_.present = true;
  }

  Scene read_atoms(const std::string& item) {
    std::vector<std::string_view> tok;
    split_fields(std::string_view(item).substr(5), ' ', tok);
    std::vector<std::string> names(tok.begin(), tok.end());
    if (auto dup = duplicate_name(names)) throw InputError(where(*dup), "column appears twice in ITEM: ATOMS");

    const CoordinateSet* chosen = nullptr;
    int pos[3] = {-1, -1, -1};
    std::vector<bool> is_coordinate(names.size(), false);
    std::string also_present;
    for (const CoordinateSet& set : kCoordinateSets) {
      const int c[3] = {find_column(names, {set.names[0]}), find_column(names, {set.names[1]}), find_column(names, {set.names[2]})};
      for (int i : c)
        if (i >= 0) is_coordinate[static_cast<std::size_t>(i)] = true;
      if (c[0] < 0 || c[1] < 0 || c[2] < 0) continue;
      if (!chosen) {
        chosen = &set;
        std::copy(c, c + 3, pos);
      } else {
        also_present += std::string(also_present.empty() ? "" : ", ") + set.names[0] + " " + set.names[1] + " " + set.names[2];
      }
    }
    if (!chosen)
      throw InputError(where("ATOMS"), "no complete set of coordinate columns (x y z, xu yu zu, xs ys zs or xsu ysu zsu)");
    if (chosen->scaled && !box_.present)
      throw InputError(where("ATOMS"), "scaled coordinates need an ITEM: BOX BOUNDS before ITEM: ATOMS");

    const RadiusColumn radius = find_radius_column(names);
    ColumnLayout layout;
    for (int axis = 0; axis < 3; ++axis) layout.position_fields[axis] = chosen->names[static_cast<std::size_t>(axis)];
    layout.has_radius = radius.index >= 0;
    if (layout.has_radius) layout.radius_field = names[static_cast<std::size_t>(radius.index)];
    std::vector<int> attribute_columns;
    for (int c = 0; c < static_cast<int>(names.size()); ++c) {
      if (is_coordinate[static_cast<std::size_t>(c)] || c == radius.index) continue;
      attribute_columns.push_back(c);
      layout.attribute_names.push_back(names[static_cast<std::size_t>(c)]);
    }

    SceneBuilder builder(path_, "lammps dump (timestep " + std::to_string(*timestep_) + ")", options_, std::move(layout));
    builder.declare_count(*atoms_, reader_.file_size() / 6, RecordRef::line(reader_.line_number()));  // "1 2 3\n"
    if (options_.step_start)
      builder.add_note("step " + std::to_string(options_.step_start->index) + " of the series, timestep " + std::to_string(*timestep_));
    else
      builder.add_note("timestep " + std::to_string(*timestep_) +
                       (options_.timestep ? "" : " (the first; --timestep N loads another)"));
    builder.add_note(std::string("positions from columns ") + chosen->description +
                     (also_present.empty() ? "" : "; also in the file, not loaded: " + also_present));

    const Box& b = box_;
    const double l[3] = {b.hi[0] - b.lo[0], b.hi[1] - b.lo[1], b.hi[2] - b.lo[2]};
    std::vector<double> values(names.size());
    std::vector<float> attributes(attribute_columns.size());
    std::string_view line;
    for (std::uint64_t i = 0; i < *atoms_; ++i) {
      if (!reader_.next(line)) throw truncated_block();
      split_fields(line, ' ', tok);
      if (tok.size() != names.size())
        throw InputError(where(), "expected " + std::to_string(names.size()) + " columns as in ITEM: ATOMS, found " +
                                      std::to_string(tok.size()));
      for (std::size_t c = 0; c < names.size(); ++c)
        if (!parse_number(tok[c], values[c])) throw InputError(where(names[c]), "not a number: " + quoted_field(tok[c]));
      double p[3] = {values[static_cast<std::size_t>(pos[0])], values[static_cast<std::size_t>(pos[1])],
                     values[static_cast<std::size_t>(pos[2])]};
      // A non-finite scaled value would spread through the box mapping (inf * 0 tilt = NaN) and be
      // reported on the wrong axis; left unmapped, SceneBuilder names its own column and value.
      if (chosen->scaled && std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) {
        const double s[3] = {p[0], p[1], p[2]};
        p[0] = b.lo[0] + s[0] * l[0] + s[1] * b.xy + s[2] * b.xz;
        p[1] = b.lo[1] + s[1] * l[1] + s[2] * b.yz;
        p[2] = b.lo[2] + s[2] * l[2];
      }
      double r = radius.index >= 0 ? values[static_cast<std::size_t>(radius.index)] : 0.0;
      if (radius.is_diameter) r *= 0.5;
      for (std::size_t a = 0; a < attribute_columns.size(); ++a)
        attributes[a] = static_cast<float>(values[static_cast<std::size_t>(attribute_columns[a])]);
      builder.add(p, r, attributes.data(), RecordRef::line(reader_.line_number()));
    }
    return std::move(builder).finish();
  }

  const std::string& path_;
  const LoadOptions& options_;
  LineReader reader_;
  std::optional<std::int64_t> timestep_;
  std::optional<std::uint64_t> atoms_;
  Box box_;
  std::vector<std::int64_t> timesteps_seen_;
};

}  // namespace

Scene load_lammps_dump(const std::string& path, const LoadOptions& options) { return DumpReader(path, options).load(); }

}  // namespace vicinity
