// SceneCatalog: the scenes a server holds, by id, and the data directory new ones may be loaded
// from. Each CatalogScene is immutable once added (the particles, their statistics and geometry
// hash, the crop sessions start with, the scene's own textures) apart from its thread-safe crop
// BVH cache, and is shared by pointer: sessions rendering it, bake jobs baking it and REST
// requests describing it keep it alive. The catalog is also the bake runner's SceneRegistry, and
// it hands out the textures of finished bakes (SceneTextures, loaded on first use, shared while
// used). Thread-safe: the service thread, REST workers, render workers and the runner share it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "catalog/BvhCache.h"
#include "catalog/SceneTextures.h"
#include "jobs/JobRunner.h"
#include "jobs/JobStore.h"
#include "scene/Crop.h"
#include "scene/LoadOptions.h"
#include "scene/Scene.h"
#include "scene/SceneStats.h"
#include "scene/SeriesIndex.h"
#include "trace/EmbreeDevice.h"

namespace vicinity {

class StepCache;

// Where a CatalogScene that is one step of a served series (catalog/StepCache.h) comes from.
struct SeriesStep {
  std::string series_id;
  std::size_t index = 0;
  StepInfo info;
};

struct CatalogScene {
  CatalogScene(std::string scene_id, std::filesystem::path source_path, Scene loaded, Crop initial, EmbreeDevice& device);
  CatalogScene(const CatalogScene&) = delete;
  CatalogScene& operator=(const CatalogScene&) = delete;

  std::string id;                        // [A-Za-z0-9._-]+, unique in the catalog; fixed once added
  const std::filesystem::path source;    // absolute path of the file it was loaded from
  const Scene scene;
  const SceneStats stats;
  const std::uint64_t hash;              // geometry_hash(scene): part of every bake's content address
  const Crop initial_crop;               // sessions start with it (serve's --crop-box; else everything)
  const Bounds3d initial_bounds;         // of the initial crop's spheres: what the default camera frames
  std::shared_ptr<const SceneTextures> textures;  // the scene's own (serve --textures); set before add()
  LoadOptions load_options;  // what it was loaded with (a bake launcher's command line repeats them); set before add()
  std::optional<SeriesStep> step;  // set (before it is shared) when it is one step of a served series
  mutable BvhCache bvhs;
};

// A loadable file in the data directory.
struct DataFile {
  std::string path;  // relative to the data directory, '/'-separated
  std::uintmax_t bytes = 0;
  std::string scene;  // the id it is loaded as; empty when not loaded
};

class SceneCatalog final : public SceneRegistry {
 public:
  // `data_dir` empty: no directory, load_data_file() refuses. Otherwise it must exist. Bake
  // results are loaded at `storage` (serve --texture-storage).
  SceneCatalog(EmbreeDevice& device, std::filesystem::path data_dir, TextureStorage storage = kDefaultTextureStorage);

  // Makes a CatalogScene (id from the file name's stem, made unique) for the caller to finish
  // (textures) and add(). Add nothing else to it once added.
  std::shared_ptr<CatalogScene> make(const std::filesystem::path& source, Scene scene, Crop initial_crop);
  void add(std::shared_ptr<const CatalogScene> scene);

  // A scene by id; a series' step by "<series>@<k>" and a series' id give its step (its initial
  // step for the bare id), loaded on the calling thread when no one holds it: throws InputError
  // (file, line) when that step does not load. nullptr when there is no such scene or step.
  std::shared_ptr<const CatalogScene> find(const std::string& id) const;
  std::vector<std::shared_ptr<const CatalogScene>> list() const;  // in the order they were added
  std::size_t size() const;  // scenes and series

  // A series of timesteps served as its steps (serve --scene with a multi-step source). Its id
  // must be free, as a scene's.
  void add_series(std::shared_ptr<StepCache> series);
  std::shared_ptr<StepCache> series(const std::string& id) const;
  std::vector<std::shared_ptr<StepCache>> series_list() const;
  // The series `scene` is a step of (nullptr for a single scene).
  std::shared_ptr<StepCache> series_of(const CatalogScene& scene) const;
  // A free id made of `stem` (as make() chooses them).
  std::string free_id(const std::string& stem) const;

  struct Loaded {
    std::shared_ptr<const CatalogScene> scene;
    bool created = false;  // false: that file was already loaded
  };
  // Loads `relative` (a path inside the data directory; an absolute one only if it lies inside)
  // as a new scene, or returns the one already loaded from that file. Throws DataPathError for
  // a path outside the directory (or no directory), FileMissing when there is no such regular
  // file, InputError (the loader's, naming file and line) when it does not load. Loading runs on
  // the calling thread; two callers loading one file may both load it, one wins.
  Loaded load_data_file(const std::string& relative, const LoadOptions& options = {});
  std::vector<DataFile> data_files() const;  // recursive, sorted, files with a known extension
  const std::filesystem::path& data_dir() const { return data_dir_; }

  // Remember the scenes loaded from the data directory in `file` (one "id<TAB>path" line each,
  // written atomically after every load), so that a restarted server can restore() them with
  // the same ids and the bake jobs queued for them still find their scene.
  void persist_to(std::filesystem::path file);
  struct Restored {
    std::size_t loaded = 0;
    std::vector<std::string> errors;  // one line per scene that could not be loaded again
  };
  Restored restore(const LoadOptions& options = {});

  // The result of a done bake job of one of these scenes, as textures for that job's crop;
  // shared with every session that uses it while any does. Throws InputError when the job's
  // scene is not in the catalog or its file is gone. Loading happens at the first set() call.
  std::shared_ptr<const SceneTextures> bake_textures(const Job& job);

  // SceneRegistry (bake jobs): the BVH of the job's crop, from the scene's cache.
  std::shared_ptr<const SphereBvh> bvh(const std::string& scene, const Crop& crop) override;
  std::uint64_t geometry_hash(const std::string& scene) override;

 private:
  Loaded load(const std::string& relative, const LoadOptions& options, const std::string& preferred_id);
  void persist();
  // mutex_ held:
  std::string unique_id(const std::string& stem) const;
  std::shared_ptr<const CatalogScene> find_locked(const std::string& id) const;
  std::shared_ptr<StepCache> series_locked(const std::string& id) const;

  EmbreeDevice& device_;
  std::filesystem::path data_dir_;  // canonical, or empty
  TextureStorage texture_storage_;
  mutable std::mutex mutex_;
  std::vector<std::shared_ptr<const CatalogScene>> scenes_;
  std::vector<std::shared_ptr<StepCache>> series_;
  std::map<std::string, std::weak_ptr<const SceneTextures>> bake_textures_;
  std::mutex persist_mutex_;  // one writer of persist_file_ at a time, in load order
  std::filesystem::path persist_file_;
  std::vector<std::pair<std::string, std::string>> persisted_;  // id, path relative to data_dir_
};

// The REST layer maps these to 403 and 404.
class DataPathError : public InputError {
 public:
  using InputError::InputError;
};
class FileMissing : public InputError {
 public:
  using InputError::InputError;
};

// Whether `path` names a file the scene loaders read, by its extension (Loader.h's list).
bool loadable_extension(const std::filesystem::path& path);

}  // namespace vicinity
