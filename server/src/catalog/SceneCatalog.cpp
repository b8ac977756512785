#include "catalog/SceneCatalog.h"

#include <algorithm>
#include <fstream>

#include "base/AtomicFile.h"
#include "catalog/StepCache.h"
#include "jobs/JobParams.h"
#include "scene/Loader.h"
#include "scene/SceneHash.h"

namespace vicinity {

namespace fs = std::filesystem;

CatalogScene::CatalogScene(std::string scene_id, fs::path source_path, Scene loaded, Crop initial, EmbreeDevice& device)
    : id(std::move(scene_id)), source(std::move(source_path)), scene(std::move(loaded)), stats(compute_stats(scene)),
      hash(geometry_hash(scene)), initial_crop(std::move(initial)),
      initial_bounds(selection_bounds(scene, select(scene, initial_crop))), bvhs(device, scene, hidden_surfaces_for(stats.overlaps)) {}

bool loadable_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const std::string name = path.filename().string();
  return ext == "txt" || format_from_name(ext).has_value() || name.rfind("dump.", 0) == 0 || name.rfind("data.", 0) == 0;
}

SceneCatalog::SceneCatalog(EmbreeDevice& device, fs::path data_dir, TextureStorage storage) : device_(device), texture_storage_(storage) {
  if (data_dir.empty()) return;
  std::error_code ec;
  data_dir_ = fs::canonical(data_dir, ec);
  if (ec || !fs::is_directory(data_dir_))
    throw InputError(InputLocation{data_dir.string(), std::nullopt, std::nullopt, "data"}, "not a directory (--data)");
}

std::string SceneCatalog::unique_id(const std::string& stem) const {
  std::string base;
  for (const char c : stem) base += std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' ? c : '_';
  if (base.empty() || base == "." || base == "..") base = "scene";
  const auto taken = [&](const std::string& id) {
    return std::any_of(scenes_.begin(), scenes_.end(), [&](const auto& s) { return s->id == id; }) ||
           std::any_of(series_.begin(), series_.end(), [&](const auto& s) { return s->id() == id; });
  };
  if (!taken(base)) return base;
  for (int n = 2;; ++n)
    if (const std::string id = base + "-" + std::to_string(n); !taken(id)) return id;
}

std::shared_ptr<CatalogScene> SceneCatalog::make(const fs::path& source, Scene scene, Crop initial_crop) {
  std::string id;
  {
    const std::lock_guard lock(mutex_);
    id = unique_id(source.stem().string());
  }
  std::error_code ec;
  fs::path absolute = fs::absolute(source, ec);
  return std::make_shared<CatalogScene>(std::move(id), ec ? source : absolute, std::move(scene), std::move(initial_crop),
                                        device_);
}

std::string SceneCatalog::free_id(const std::string& stem) const {
  const std::lock_guard lock(mutex_);
  return unique_id(stem);
}

void SceneCatalog::add(std::shared_ptr<const CatalogScene> scene) {
  const std::lock_guard lock(mutex_);
  // make() chose a free id, but another make() may have chosen the same one before either add().
  if (find_locked(scene->id) || series_locked(scene->id)) throw InputError("scene id '" + scene->id + "' is already taken");
  scenes_.push_back(std::move(scene));
}

void SceneCatalog::add_series(std::shared_ptr<StepCache> series) {
  const std::lock_guard lock(mutex_);
  if (find_locked(series->id()) || series_locked(series->id()))
    throw InputError("scene id '" + series->id() + "' is already taken");
  series_.push_back(std::move(series));
}

std::shared_ptr<StepCache> SceneCatalog::series_locked(const std::string& id) const {
  for (const auto& s : series_)
    if (s->id() == id) return s;
  return nullptr;
}

std::shared_ptr<StepCache> SceneCatalog::series(const std::string& id) const {
  const std::lock_guard lock(mutex_);
  return series_locked(id);
}

std::vector<std::shared_ptr<StepCache>> SceneCatalog::series_list() const {
  const std::lock_guard lock(mutex_);
  return series_;
}

std::shared_ptr<StepCache> SceneCatalog::series_of(const CatalogScene& scene) const {
  return scene.step ? series(scene.step->series_id) : nullptr;
}

std::shared_ptr<const CatalogScene> SceneCatalog::find_locked(const std::string& id) const {
  for (const auto& s : scenes_)
    if (s->id == id) return s;
  return nullptr;
}

std::shared_ptr<const CatalogScene> SceneCatalog::find(const std::string& id) const {
  std::shared_ptr<StepCache> series;
  std::size_t step = 0;
  {
    const std::lock_guard lock(mutex_);
    if (auto scene = find_locked(id)) return scene;
    if ((series = series_locked(id))) {
      step = series->initial_step();
    } else if (const auto parsed = StepCache::parse_step_id(id)) {
      series = series_locked(parsed->first);
      step = parsed->second;
    }
  }
  if (!series || step >= series->size()) return nullptr;
  return series->get(step);  // loads outside the catalog's lock
}

std::vector<std::shared_ptr<const CatalogScene>> SceneCatalog::list() const {
  const std::lock_guard lock(mutex_);
  return scenes_;
}

std::size_t SceneCatalog::size() const {
  const std::lock_guard lock(mutex_);
  return scenes_.size() + series_.size();
}

namespace {

// Whether `path` (canonical) lies inside `dir` (canonical).
bool inside(const fs::path& path, const fs::path& dir) {
  const auto [d, p] = std::mismatch(dir.begin(), dir.end(), path.begin(), path.end());
  return d == dir.end();
}

}  // namespace

SceneCatalog::Loaded SceneCatalog::load_data_file(const std::string& relative, const LoadOptions& options) {
  Loaded loaded = load(relative, options, {});
  if (loaded.created) persist();
  return loaded;
}

SceneCatalog::Loaded SceneCatalog::load(const std::string& relative, const LoadOptions& options,
                                        const std::string& preferred_id) {
  const InputLocation where{relative, std::nullopt, std::nullopt, "path"};
  if (data_dir_.empty())
    throw DataPathError(where, "this server has no data directory (start it with --data DIR) to load scenes from");
  if (relative.empty() || relative.find('\0') != std::string::npos) throw InputError(where, "must be a non-empty file path");
  const fs::path asked(relative);
  const fs::path joined = asked.is_absolute() ? asked : data_dir_ / asked;
  // Refuse by the path as written before touching the file system beyond it, then again by
  // where it really leads (symbolic links).
  if (!inside(joined.lexically_normal(), data_dir_))
    throw DataPathError(where, "is outside the data directory " + data_dir_.string());
  std::error_code ec;
  const fs::path real = fs::canonical(joined, ec);
  if (ec) throw FileMissing(where, "no such file in the data directory");
  if (!inside(real, data_dir_)) throw DataPathError(where, "leads outside the data directory " + data_dir_.string());
  if (!fs::is_regular_file(real, ec)) throw FileMissing(where, "not a regular file");
  {
    const std::lock_guard lock(mutex_);
    for (const auto& s : scenes_)
      if (s->source == real) return {s, false};
  }
  Scene scene = load_scene(real.string(), options);  // InputError names the file and line
  auto made = make(real, std::move(scene), Crop{});
  made->load_options = options;
  const std::lock_guard lock(mutex_);
  for (const auto& s : scenes_)
    if (s->source == real) return {s, false};  // another request loaded it meanwhile
  if (!preferred_id.empty() && !find_locked(preferred_id)) made->id = preferred_id;
  // Another file may have taken the id meanwhile: take the next free one (nothing refers to it yet).
  else if (find_locked(made->id)) made->id = unique_id(real.stem().string());
  scenes_.push_back(made);
  persisted_.emplace_back(made->id, real.lexically_relative(data_dir_).generic_string());
  return {made, true};
}

void SceneCatalog::persist_to(fs::path file) {
  const std::lock_guard lock(persist_mutex_);
  persist_file_ = std::move(file);
}

void SceneCatalog::persist() {
  const std::lock_guard writing(persist_mutex_);
  if (persist_file_.empty()) return;
  std::string text;
  {
    const std::lock_guard lock(mutex_);
    for (const auto& [id, path] : persisted_) text += id + "\t" + path + "\n";
  }
  AtomicFile file(persist_file_);
  file.write(text);
  file.commit();
}

SceneCatalog::Restored SceneCatalog::restore(const LoadOptions& options) {
  Restored restored;
  fs::path file;
  {
    const std::lock_guard lock(persist_mutex_);
    file = persist_file_;
  }
  std::ifstream in(file);
  std::string line;
  for (std::uint64_t number = 1; std::getline(in, line); ++number) {
    const std::size_t tab = line.find('\t');
    if (tab == std::string::npos) {
      restored.errors.push_back(file.string() + ":" + std::to_string(number) + ": not 'id<TAB>path'");
      continue;
    }
    try {
      if (load(line.substr(tab + 1), options, line.substr(0, tab)).created) ++restored.loaded;
    } catch (const InputError& e) {
      restored.errors.push_back(e.what());
    }
  }
  return restored;
}

std::vector<DataFile> SceneCatalog::data_files() const {
  std::vector<DataFile> files;
  if (data_dir_.empty()) return files;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(data_dir_, fs::directory_options::skip_permission_denied, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!it->is_regular_file(ec) || !loadable_extension(it->path())) continue;
    // What load_data_file() would refuse is not offered: a link that leads outside.
    if (it->is_symlink(ec) && !inside(fs::canonical(it->path(), ec), data_dir_)) continue;
    DataFile f;
    f.path = it->path().lexically_relative(data_dir_).generic_string();
    f.bytes = it->file_size(ec);
    files.push_back(std::move(f));
  }
  std::sort(files.begin(), files.end(), [](const DataFile& a, const DataFile& b) { return a.path < b.path; });
  const std::lock_guard lock(mutex_);
  for (DataFile& f : files) {
    const fs::path absolute = data_dir_ / f.path;
    for (const auto& s : scenes_)
      if (s->source == absolute) f.scene = s->id;
  }
  return files;
}

std::shared_ptr<const SceneTextures> SceneCatalog::bake_textures(const Job& job) {
  const auto scene = find(job.scene);
  if (!scene) throw InputError("bake " + job.id + " is of scene '" + job.scene + "', which this server does not hold");
  std::error_code ec;
  if (!fs::is_regular_file(job.result_path, ec)) throw InputError("bake " + job.id + ": its result file is missing");
  const std::lock_guard lock(mutex_);
  for (auto it = bake_textures_.begin(); it != bake_textures_.end();)
    it = it->second.expired() ? bake_textures_.erase(it) : std::next(it);
  if (auto existing = bake_textures_[job.id].lock()) return existing;
  // The textures refer to the scene's particles: the holder keeps the scene alive with them.
  struct Holder {
    Holder(std::shared_ptr<const CatalogScene> s, const Job& j, TextureStorage storage)
        : scene(std::move(s)),
          textures(j.result_path, scene->scene, parse_crop(j.crop), parse_params(j.params).resolution, j.id, storage) {}
    std::shared_ptr<const CatalogScene> scene;
    SceneTextures textures;
  };
  const auto holder = std::make_shared<const Holder>(scene, job, texture_storage_);
  std::shared_ptr<const SceneTextures> textures(holder, &holder->textures);
  bake_textures_[job.id] = textures;
  return textures;
}

std::uint64_t SceneCatalog::geometry_hash(const std::string& scene) {
  const auto s = find(scene);
  if (!s) throw InputError(InputLocation{scene, std::nullopt, std::nullopt, "scene"}, "no such scene on this server");
  return s->hash;
}

std::shared_ptr<const SphereBvh> SceneCatalog::bvh(const std::string& scene, const Crop& crop) {
  const auto s = find(scene);
  if (!s) throw InputError(InputLocation{scene, std::nullopt, std::nullopt, "scene"}, "no such scene on this server");
  // The BVH refers to the scene's particles but keeps nothing of it alive, and a series' step
  // may leave the step cache while its bake runs: the pointer the runner holds keeps both.
  struct Holder {
    std::shared_ptr<const CatalogScene> scene;
    std::shared_ptr<const SphereBvh> bvh;
  };
  auto holder = std::make_shared<const Holder>(Holder{s, s->bvhs.get(crop, describe(crop))});
  const SphereBvh* bvh = holder->bvh.get();
  return std::shared_ptr<const SphereBvh>(std::move(holder), bvh);
}

}  // namespace vicinity
