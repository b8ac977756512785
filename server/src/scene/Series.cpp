#include "scene/Series.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "base/InputError.h"
#include "scene/Loader.h"
#include "scene/StepScanner.h"

namespace vicinity {

namespace {

std::string location(const std::string& file, std::uint64_t line) { return file + ":" + std::to_string(line); }

std::string describe_step(std::size_t k, const StepInfo& step) {
  std::string out = "step " + std::to_string(k);
  if (step.timestep) out += " (timestep " + std::to_string(*step.timestep) + ")";
  return out;
}

// Adds a scanned step to the index unless its columns differ from the series' first step;
// notes timesteps that do not increase.
void add_step(SeriesIndex& index, const ScannedStep& scanned, StepInfo step, const std::string& file) {
  if (index.steps.empty() && index.columns.empty()) index.columns = scanned.columns;
  if (scanned.columns != index.columns) {
    index.problems.push_back(location(file, scanned.line) + ": the step" +
                             (step.timestep ? " of timestep " + std::to_string(*step.timestep) : std::string()) +
                             " has the columns '" + scanned.columns + "' but the series' first step has '" + index.columns +
                             "': left out of the series");
    return;
  }
  if (!index.steps.empty() && step.timestep && index.steps.back().timestep && *step.timestep <= *index.steps.back().timestep)
    index.problems.push_back(location(file, scanned.line) + ": warning: timestep " + std::to_string(*step.timestep) + " follows " +
                             std::to_string(*index.steps.back().timestep) +
                             ": timesteps do not increase (steps keep the file's order; --timestep picks the first with a value)");
  index.steps.push_back(step);
}

Format format_of(const std::string& file, const LoadOptions& options) {
  return options.format == Format::Auto ? detect_format(file) : options.format;
}

bool multi_step_format(Format f) { return f == Format::Lammps || f == Format::Xyz; }

}  // namespace

std::vector<std::int64_t> step_ids(const Scene& scene, const std::string& where) {
  const Attribute* id = scene.find_attribute("id");
  if (!id || id->categorical()) return {};
  std::vector<std::int64_t> ids(id->values.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const float v = id->values[i];
    // Ids are float32 attributes: exact up to 2^24; past that two ids may read as one.
    if (!std::isfinite(v) || std::fabs(v) > 16777216.f) return {};
    ids[i] = static_cast<std::int64_t>(v);
  }
  const auto duplicate = [&](std::size_t first, std::size_t second) {
    return InputError(where + ": id " + std::to_string(ids[second]) + " appears twice (particles " + std::to_string(first) + " and " +
                      std::to_string(second) + " of the step, counted from 0); ids must be unique within a step");
  };
  if (ids.empty()) return ids;
  const auto [lo, hi] = std::minmax_element(ids.begin(), ids.end());
  const auto range = static_cast<std::size_t>(*hi - *lo) + 1;
  if (range <= 8 * ids.size() + 1024) {
    // Dense ids (the usual 1..N): one pass over a first-seen table, no sort on the load path.
    std::vector<std::int32_t> first(range, -1);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      std::int32_t& seen = first[static_cast<std::size_t>(ids[i] - *lo)];
      if (seen >= 0) throw duplicate(static_cast<std::size_t>(seen), i);
      seen = static_cast<std::int32_t>(i);
    }
    return ids;
  }
  std::vector<std::uint32_t> order(ids.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return ids[a] != ids[b] ? ids[a] < ids[b] : a < b; });
  for (std::size_t i = 1; i < order.size(); ++i)
    if (ids[order[i]] == ids[order[i - 1]]) throw duplicate(order[i - 1], order[i]);
  return ids;
}

SceneSeries::SceneSeries(std::string source, SeriesOptions options) : source_(std::move(source)), options_(std::move(options)) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::string> files = series_files(source_);
  const Format format = format_of(files.front(), options_.load);
  const auto locations = options_.keep_index ? index_locations(source_, options_.state_dir) : std::vector<std::filesystem::path>{};
  report_.note = "no index yet";
  for (const auto& path : locations) {
    std::optional<SeriesIndex> kept = read_index_file(path);
    if (!kept) continue;
    bool fresh = kept->source == source_ && kept->format == format && kept->files.size() == files.size();
    for (std::size_t i = 0; fresh && i < files.size(); ++i)
      fresh = kept->files[i].path == files[i] && kept->files[i].stamp == stamp_of(files[i]);
    if (fresh) {
      index_ = std::move(*kept);
      report_ = {true, 0, path.string(), ""};
      break;
    }
    report_.note = "the index " + path.string() + " was stale (the source changed since it was built)";
  }
  if (!report_.from_index) {
    index_ = build();
    if (worth_keeping(index_)) {
      const std::string failure = save(index_, report_.index_path);
      if (!failure.empty()) report_.note += "; index not kept: " + failure;
    }
  }
  report_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Format SceneSeries::format() const {
  std::lock_guard lock(mutex_);
  return index_.format;
}

std::size_t SceneSeries::size() const {
  std::lock_guard lock(mutex_);
  return index_.steps.size();
}

StepInfo SceneSeries::step(std::size_t k) const {
  std::lock_guard lock(mutex_);
  return index_.steps.at(k);
}

std::vector<StepInfo> SceneSeries::steps() const {
  std::lock_guard lock(mutex_);
  return index_.steps;
}

std::string SceneSeries::file_of(const StepInfo& step) const {
  std::lock_guard lock(mutex_);
  return index_.files.at(step.file).path;
}

std::vector<std::string> SceneSeries::problems() const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> out = index_.problems;
  if (!index_.tail_problem.empty()) out.push_back(index_.tail_problem);
  return out;
}

bool SceneSeries::has_many_steps_in_one_file() const {
  std::lock_guard lock(mutex_);
  return index_.kind == SeriesIndex::Kind::InFile;
}

std::optional<std::size_t> SceneSeries::find_timestep(std::int64_t timestep) const {
  std::lock_guard lock(mutex_);
  for (std::size_t k = 0; k < index_.steps.size(); ++k)
    if (index_.steps[k].timestep == timestep) return k;
  return std::nullopt;
}

SeriesIndex SceneSeries::build() const {
  SeriesIndex index;
  index.source = source_;
  const std::vector<std::string> files = series_files(source_);
  index.format = format_of(files.front(), options_.load);
  const bool one_file = files.size() == 1 && !std::filesystem::is_directory(source_) && !is_glob_pattern(source_);
  if (one_file && multi_step_format(index.format)) {
    index.kind = SeriesIndex::Kind::InFile;
    index.files.push_back({files.front(), stamp_of(files.front())});
    scan_in_file_from_end(index);
  } else {
    index.kind = SeriesIndex::Kind::Files;
    for (const std::string& f : files) {
      const Format format = format_of(f, options_.load);
      if (format != index.format)
        throw InputError(f + ": " + std::string(format_name(format)) + ", but " + files.front() + " (the series' first file) is " +
                         std::string(format_name(index.format)) + ": every file of a series must have the same format");
      index.files.push_back({f, stamp_of(f)});
    }
    add_file_steps(index, 0);
  }
  if (index.steps.empty()) {
    const std::vector<std::string>& p = index.problems;
    throw InputError(!index.tail_problem.empty() ? index.tail_problem
                     : !p.empty()                ? p.front()
                                                 : source_ + ": no complete step");
  }
  return index;
}

void SceneSeries::scan_in_file_from_end(SeriesIndex& index) const {
  const IndexedFile& file = index.files.front();
  StepScan scan = scan_steps(file.path, index.format, index.end_offset, index.end_line);
  for (const ScannedStep& s : scan.steps) add_step(index, s, {0, s.offset, s.line, s.count, s.timestep, s.time}, file.path);
  index.end_offset = scan.end_offset;
  index.end_line = scan.end_line;
  index.tail_problem = scan.problems.empty() ? std::string() : scan.problems.front();
}

void SceneSeries::add_file_steps(SeriesIndex& index, std::size_t first_file) const {
  for (std::size_t f = first_file; f < index.files.size(); ++f) {
    const std::string& path = index.files[f].path;
    try {
      if (const Format format = format_of(path, options_.load); format != index.format)
        throw InputError(path + ": " + std::string(format_name(format)) + ", but the series is " + std::string(format_name(index.format)) +
                         ": every file of a series must have the same format");
      const ScannedStep s = scan_file_header(path, index.format);
      const std::optional<std::int64_t> timestep = s.timestep ? s.timestep : number_in_name(path);
      add_step(index, s, {f, 0, 1, s.count, timestep, s.time}, path);
    } catch (const InputError& e) {
      index.problems.push_back(std::string(e.what()) + " (left out of the series)");
    }
  }
}

bool SceneSeries::worth_keeping(const SeriesIndex& index) const {
  // A one-step file lists itself faster than an index could be read: keep none beside it.
  return options_.keep_index && (index.steps.size() > 1 || index.files.size() > 1);
}

std::string SceneSeries::save(const SeriesIndex& index, std::string& written_to) const {
  std::string failures;
  for (const auto& path : index_locations(source_, options_.state_dir)) {
    try {
      write_index_file(index, path);
      written_to = path.string();
      return {};
    } catch (const InputError& e) {
      failures += std::string(failures.empty() ? "" : "; ") + e.what();
    }
  }
  return failures;
}

LoadedStep SceneSeries::load_step(std::size_t k) const {
  StepInfo info;
  std::string file;
  bool in_file = false;
  LoadOptions load = options_.load;
  {
    std::lock_guard lock(mutex_);
    if (k >= index_.steps.size())
      throw InputError(source_ + ": no step " + std::to_string(k) + "; the series has " + std::to_string(index_.steps.size()) +
                       " (0 to " + std::to_string(index_.steps.size() - 1) + ")");
    info = index_.steps[k];
    file = index_.files[info.file].path;
    in_file = index_.kind == SeriesIndex::Kind::InFile;
    load.format = index_.format;
  }
  load.timestep.reset();
  load.step_start.reset();
  if (in_file) load.step_start = StepStart{info.offset, info.line - 1, k};
  Scene scene = load_scene(file, load);
  std::vector<std::int64_t> ids = step_ids(scene, (in_file ? location(file, info.line) : file) + ": " + describe_step(k, info));
  return {k, info, std::move(file), std::move(scene), std::move(ids)};
}

RefreshResult SceneSeries::refresh() {
  std::lock_guard serial(refresh_mutex_);
  SeriesIndex next;
  {
    std::lock_guard lock(mutex_);
    next = index_;
  }
  RefreshResult result;
  const std::size_t before = next.steps.size();
  std::string changed;  // why the series must be listed again, if it must
  if (next.kind == SeriesIndex::Kind::InFile) {
    IndexedFile& file = next.files.front();
    const FileStamp now = stamp_of(file.path);
    if (now == file.stamp) return result;
    if (now.inode != file.stamp.inode) changed = file.path + ": the file was replaced (a new file under the same name)";
    else if (now.size < file.stamp.size)
      changed = file.path + ": the file shrank from " + std::to_string(file.stamp.size) + " to " + std::to_string(now.size) + " bytes";
    else if (now.size == file.stamp.size) changed = file.path + ": the file was rewritten in place (same size, new mtime)";
    if (changed.empty()) {  // grew: an append, scanned from the end of the last complete step
      file.stamp = now;
      scan_in_file_from_end(next);
    }
  } else {
    std::vector<std::string> files;
    try {
      files = series_files(source_);
    } catch (const InputError& e) {
      changed = e.what();
    }
    for (std::size_t i = 0; changed.empty() && i < next.files.size(); ++i) {
      if (i >= files.size() || files[i] != next.files[i].path) changed = source_ + ": files of the series were removed or renamed";
      else if (stamp_of(files[i]) != next.files[i].stamp) changed = files[i] + ": the file changed since the series was indexed";
    }
    if (changed.empty()) {
      if (files.size() == next.files.size()) return result;
      const std::size_t first_new = next.files.size();
      for (std::size_t i = first_new; i < files.size(); ++i) next.files.push_back({files[i], stamp_of(files[i])});
      add_file_steps(next, first_new);
    }
  }
  if (!changed.empty()) {
    next = build();
    result.reindexed = true;
    result.error = changed + ": the series was indexed again from its start (its steps may have changed)";
  } else {
    result.added = next.steps.size() - before;
  }
  if (worth_keeping(next)) {
    std::string ignored;
    (void)save(next, ignored);  // a failed write costs only the next open's scan
  }
  std::lock_guard lock(mutex_);
  index_ = std::move(next);
  return result;
}

std::string steps_of(const SceneSeries& series) {
  const std::size_t n = series.size();
  return "the series has " + std::to_string(n) + " steps (0.." + std::to_string(n - 1) + ")";
}

}  // namespace vicinity
