// BvhCache: the per-server cache of crop BVHs, keyed by the crop's canonical description
// (scene/SceneHash.h describe()), so sessions that look at the same crop share one SphereBvh,
// built once. The cache holds only weak references: a BVH lives while some session uses it
// and is freed with its last user (entries of freed BVHs are swept on the next lookup).
// Thread-safe; get() runs on render workers and may build (in the caller's TBB arena).
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "scene/Crop.h"
#include "scene/Scene.h"
#include "trace/EmbreeDevice.h"
#include "trace/SphereBvh.h"

namespace vicinity {

class BvhCache {
 public:
  // `hidden`: whether the BVHs get a surface scene for renders (trace/SphereBvh.h).
  BvhCache(EmbreeDevice& device, const Scene& scene, HiddenSurfaces hidden = HiddenSurfaces::kKeep)
      : device_(device), scene_(scene), hidden_(hidden) {}

  // The BVH of `crop` (whose description is `key`), built if no session holds it. Throws
  // InputError for a crop select() refuses. Concurrent callers of one key wait for one build.
  std::shared_ptr<const SphereBvh> get(const Crop& crop, const std::string& key);

  std::size_t live() const;    // BVHs some session holds
  std::size_t builds() const;  // built since start (tests: sharing means one build)

 private:
  struct Slot {
    std::mutex build;  // held while building, so a second session waits instead of building too
    std::weak_ptr<const SphereBvh> bvh;
  };

  EmbreeDevice& device_;
  const Scene& scene_;
  const HiddenSurfaces hidden_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Slot>> slots_;
  std::size_t builds_ = 0;
};

}  // namespace vicinity
