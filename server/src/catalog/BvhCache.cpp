#include "catalog/BvhCache.h"

#include <tbb/task_arena.h>

namespace vicinity {

std::shared_ptr<const SphereBvh> BvhCache::get(const Crop& crop, const std::string& key) {
  std::shared_ptr<Slot> slot;
  {
    const std::lock_guard lock(mutex_);
    for (auto it = slots_.begin(); it != slots_.end();) {  // sweep the entries of freed BVHs
      if (it->first != key && it->second->bvh.expired() && it->second.use_count() == 1) it = slots_.erase(it);
      else ++it;
    }
    std::shared_ptr<Slot>& s = slots_[key];
    if (!s) s = std::make_shared<Slot>();
    slot = s;
  }
  const std::lock_guard building(slot->build);
  if (auto bvh = slot->bvh.lock()) return bvh;
  // Isolated: while this thread waits inside Embree's parallel build it must not pick up another
  // session's render task, which could ask for this same slot and deadlock on its mutex.
  std::shared_ptr<const SphereBvh> bvh;
  tbb::this_task_arena::isolate([&] { bvh = std::make_shared<const SphereBvh>(device_, scene_, select(scene_, crop), hidden_); });
  slot->bvh = bvh;
  {
    const std::lock_guard lock(mutex_);
    ++builds_;
  }
  return bvh;
}

std::size_t BvhCache::live() const {
  const std::lock_guard lock(mutex_);
  std::size_t n = 0;
  for (const auto& [key, slot] : slots_) n += slot->bvh.expired() ? 0 : 1;
  return n;
}

std::size_t BvhCache::builds() const {
  const std::lock_guard lock(mutex_);
  return builds_;
}

}  // namespace vicinity
