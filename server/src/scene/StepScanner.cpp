#include "scene/StepScanner.h"

#include <cstdlib>

#include "base/InputError.h"
#include "scene/Fields.h"
#include "scene/FileReader.h"

namespace vicinity {

namespace {

bool starts_with(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

std::string at_line(const std::string& path, std::uint64_t line, const std::string& what) {
  return InputError::format(InputLocation::at_line(path, line), what);
}

// The LAMMPS dump scan: a small state machine over the block headers. Inside a block, lines that
// are not ITEM: lines (box bounds, TIME values) are passed over; the atom lines are skipped by count.
class DumpScan {
 public:
  DumpScan(const std::string& path, std::uint64_t offset, std::uint64_t line_before) : path_(path), reader_(path, offset) {
    reader_.continue_line_numbers_after(line_before);
    scan_.end_offset = offset;
    scan_.end_line = line_before;
  }

  StepScan run() && {
    std::string_view line;
    while (reader_.next(line)) {
      const std::string_view t = trim(line);
      if (t.empty()) continue;
      if (!starts_with(t, "ITEM:")) {
        if (pending_) continue;  // a value line of BOX BOUNDS, TIME, UNITS, ...
        return fail(reader_.line_number(), "expected 'ITEM: TIMESTEP' (the start of a step), found " + quoted_field(line));
      }
      const std::string_view item = trim(t.substr(5));
      if (item == "TIMESTEP") {
        if (pending_) return fail(pending_->line, "step ends before its ITEM: ATOMS (a new ITEM: TIMESTEP at line " +
                                                      std::to_string(reader_.line_number()) + ")");
        pending_ = ScannedStep{reader_.line_offset(), reader_.line_number(), std::nullopt, std::nullopt, std::nullopt, {}};
        std::int64_t value = 0;
        if (!read_integer(value)) return stop_at_value("TIMESTEP");
        pending_->timestep = value;
      } else if (!pending_) {
        return fail(reader_.line_number(), "expected 'ITEM: TIMESTEP' (the start of a step), found " + quoted_field(line));
      } else if (starts_with(item, "NUMBER OF ATOMS")) {
        std::int64_t value = 0;
        if (!read_integer(value) || value < 0) return stop_at_value("NUMBER OF ATOMS");
        pending_->count = static_cast<std::uint64_t>(value);
      } else if (starts_with(item, "ATOMS")) {
        if (!pending_->count) return fail(reader_.line_number(), "ITEM: ATOMS before ITEM: NUMBER OF ATOMS");
        pending_->columns = std::string(trim(item.substr(5)));
        const std::uint64_t want = *pending_->count;
        const std::uint64_t got = reader_.skip(want);
        if (got != want)
          return fail(reader_.line_number(), "the file ends inside the step that begins at line " + std::to_string(pending_->line) +
                                                 " (timestep " + std::to_string(*pending_->timestep) + "): " +
                                                 std::to_string(got) + " of its " + std::to_string(want) +
                                                 " atoms; the steps before it are complete");
        scan_.steps.push_back(std::move(*pending_));
        pending_.reset();
        scan_.end_offset = reader_.offset_after_line();
        scan_.end_line = reader_.line_number();
      }
    }
    if (pending_)
      return fail(reader_.line_number(), "the file ends inside the header of the step that begins at line " +
                                             std::to_string(pending_->line) + "; the steps before it are complete");
    return std::move(scan_);
  }

 private:
  bool read_integer(std::int64_t& value) {
    std::string_view line;
    return reader_.next(line) && parse_integer(line, value);
  }

  StepScan stop_at_value(const char* item) {
    return fail(reader_.line_number(), std::string("expected the integer after ITEM: ") + item + " of the step that begins at line " +
                                           std::to_string(pending_->line));
  }

  StepScan fail(std::uint64_t line, const std::string& what) {
    scan_.problems.push_back(at_line(path_, line, what));
    return std::move(scan_);
  }

  const std::string& path_;
  LineReader reader_;
  StepScan scan_;
  std::optional<ScannedStep> pending_;
};

// "key=value" in an extended XYZ comment line (keys case-insensitive, values maybe quoted).
std::optional<std::string_view> comment_value(std::string_view comment, std::string_view key) {
  std::size_t at = 0;
  while (at < comment.size()) {
    const std::size_t start = comment.find_first_not_of(" \t", at);
    if (start == std::string_view::npos) break;
    std::size_t end = comment.find_first_of(" \t", start);
    if (end == std::string_view::npos) end = comment.size();
    const std::string_view token = comment.substr(start, end - start);
    const std::size_t eq = token.find('=');
    if (eq != std::string_view::npos && iequals(token.substr(0, eq), key)) {
      std::string_view value = token.substr(eq + 1);
      if (!value.empty() && value.front() == '"') {  // a quoted value ends at its closing quote
        value.remove_prefix(1);
        value = value.substr(0, value.find('"'));
      }
      return value;
    }
    at = end;
  }
  return std::nullopt;
}

StepScan scan_xyz(const std::string& path, std::uint64_t offset, std::uint64_t line_before) {
  LineReader reader(path, offset);
  reader.continue_line_numbers_after(line_before);
  StepScan scan;
  scan.end_offset = offset;
  scan.end_line = line_before;
  const auto fail = [&](std::uint64_t line, const std::string& what) {
    scan.problems.push_back(at_line(path, line, what));
    return std::move(scan);
  };
  std::string_view line;
  std::vector<std::string_view> tok;
  while (reader.next(line)) {
    if (trim(line).empty()) continue;
    ScannedStep step;
    step.offset = reader.line_offset();
    step.line = reader.line_number();
    std::int64_t count = 0;
    if (!parse_integer(line, count) || count < 0)
      return fail(step.line, "expected the atom count that begins a frame, found " + quoted_field(line));
    step.count = static_cast<std::uint64_t>(count);
    if (!reader.next(line)) return fail(step.line, "the file ends after the count line of the frame that begins here");
    std::int64_t value = 0;
    if (const auto v = comment_value(line, "timestep"); v && parse_integer(*v, value)) step.timestep = value;
    else if (const auto s = comment_value(line, "step"); s && parse_integer(*s, value)) step.timestep = value;
    double time = 0;
    if (const auto t = comment_value(line, "Time"); t && parse_number(*t, time)) step.time = time;
    const auto properties = comment_value(line, "Properties");
    std::uint64_t got = 0;
    if (count > 0 && reader.next(line)) {
      got = 1;
      if (properties) {
        step.columns = std::string(*properties);
      } else {
        split_fields(line, ' ', tok);
        step.columns = "xyz with " + std::to_string(tok.size()) + " columns";
      }
    }
    got += count > 0 ? reader.skip(step.count.value() - 1) : 0;
    if (got != step.count.value())
      return fail(reader.line_number(), "the file ends inside the frame that begins at line " + std::to_string(step.line) + ": " +
                                            std::to_string(got) + " of its " + std::to_string(count) +
                                            " atoms; the frames before it are complete");
    scan.steps.push_back(std::move(step));
    scan.end_offset = reader.offset_after_line();
    scan.end_line = reader.line_number();
  }
  return scan;
}

ScannedStep ply_header(const std::string& path) {
  LineReader reader(path);
  ScannedStep step;
  std::string_view line;
  std::vector<std::string_view> tok;
  bool in_vertex = false;
  while (reader.next(line)) {
    split_fields(line, ' ', tok);
    if (tok.empty()) continue;
    if (tok[0] == "end_header") return step;
    if (tok[0] == "element") {
      in_vertex = tok.size() == 3 && tok[1] == "vertex";
      std::int64_t n = 0;
      if (in_vertex && parse_integer(tok[2], n) && n >= 0) step.count = static_cast<std::uint64_t>(n);
    } else if (tok[0] == "property" && in_vertex) {
      step.columns += (step.columns.empty() ? "" : " ") + std::string(tok.back());
    }
  }
  throw InputError(path + ": no end_header line (is this a PLY file?)");
}

ScannedStep csv_header(const std::string& path) {
  LineReader reader(path);
  ScannedStep step;
  std::string_view line;
  bool header = false;
  std::uint64_t rows = 0;
  while (reader.next(line)) {
    const std::string_view t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    if (!header) {
      header = true;
      step.columns = std::string(t);
    } else {
      ++rows;
    }
  }
  if (!header) throw InputError(path + ": empty file: a CSV needs a header row naming x, y, z");
  step.count = rows;
  return step;
}

}  // namespace

StepScan scan_steps(const std::string& path, Format format, std::uint64_t offset, std::uint64_t line_before) {
  if (format == Format::Xyz) return scan_xyz(path, offset, line_before);
  return DumpScan(path, offset, line_before).run();
}

ScannedStep scan_file_header(const std::string& path, Format format) {
  switch (format) {
    case Format::Lammps:
    case Format::Xyz: {
      StepScan scan = scan_steps(path, format);
      if (scan.steps.empty())
        throw InputError(scan.problems.empty() ? path + ": no complete step" : scan.problems.front());
      ScannedStep first = std::move(scan.steps.front());
      first.offset = 0;  // a numbered series loads each file from its start
      first.line = 1;
      return first;
    }
    case Format::Ply: return ply_header(path);
    case Format::Csv: return csv_header(path);
    default: return ScannedStep{0, 1, std::nullopt, std::nullopt, std::nullopt, {}};
  }
}

}  // namespace vicinity
