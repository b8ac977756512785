// TileDealer: hands a frame's tiles to the threads rendering it, so that one slow frame cannot
// hold every render worker. Tiles are taken one at a time from an atomic counter. A helper (a
// worker that joined the frame, not the thread that called Renderer::render) gives its tile back
// and leaves when other renders wait in the arena and the frame has run longer than
// RenderStop::share_after: it is then back in the arena, where TBB hands it the waiting render
// (a worker steals before it looks at enqueued tasks, so without this a stalled frame kept both
// workers of a 2-core server until it ended). The calling thread renders what helpers gave back.
// A given-back tile is rendered again from scratch (a tile's output depends only on its pixels),
// so the image is bit for bit the same whoever renders which tile.
#pragma once

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "render/RenderStop.h"

namespace vicinity {

class TileDealer {
 public:
  TileDealer(int tiles, const RenderStop& stop)
      : tiles_(tiles), stop_(stop), master_(std::this_thread::get_id()),
        share_after_(std::chrono::steady_clock::now() + stop.share_after) {}

  bool all_done() const { return done_.load() == tiles_; }
  bool on_master() const { return std::this_thread::get_id() == master_; }

  // Whether a helper should leave now (any thread; cheap when nothing waits: one atomic load).
  bool helper_should_yield() const {
    return stop_.others_waiting && stop_.others_waiting->load(std::memory_order_relaxed) > 0 &&
           std::chrono::steady_clock::now() >= share_after_;
  }

  // Renders tiles with render_tile(tile, yield) until none is left, the frame is stopped, or (on a
  // helper) it should yield. render_tile returns false when it gave up on the tile because
  // yield() said so; the tile is then dealt again.
  template <typename RenderTile>
  void work(RenderTile&& render_tile) {
    const bool master = on_master();
    const auto yield = [&] { return !master && helper_should_yield(); };
    for (;;) {
      if (stop_.requested() || yield()) return;
      const int tile = take();
      if (tile < 0) return;
      if (render_tile(tile, yield)) done_.fetch_add(1);
      else give_back(tile);
    }
  }

 private:
  int take() {
    if (returned_.load() > 0) {
      const std::lock_guard lock(mutex_);
      if (!given_back_.empty()) {
        const int tile = given_back_.back();
        given_back_.pop_back();
        returned_.fetch_sub(1);
        return tile;
      }
    }
    const int tile = next_.fetch_add(1);
    return tile < tiles_ ? tile : -1;
  }
  void give_back(int tile) {
    const std::lock_guard lock(mutex_);
    given_back_.push_back(tile);
    returned_.fetch_add(1);
  }

  const int tiles_;
  const RenderStop& stop_;
  const std::thread::id master_;
  const std::chrono::steady_clock::time_point share_after_;
  std::atomic<int> next_{0}, done_{0}, returned_{0};
  std::mutex mutex_;
  std::vector<int> given_back_;
};

}  // namespace vicinity
