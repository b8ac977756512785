#include "session/RenderScheduler.h"

#include <gtest/gtest.h>

#include <future>

namespace vicinity::session {
namespace {

TEST(RenderScheduler, DepthCountsTasksUntilTheyFinish) {
  RenderScheduler scheduler(2);
  EXPECT_EQ(scheduler.depth(), 0);
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  for (int i = 0; i < 3; ++i) scheduler.submit([released] { released.wait(); });
  EXPECT_EQ(scheduler.depth(), 3);  // two rendering, one queued: none can finish before the release
  release.set_value();
  scheduler.wait();
  EXPECT_EQ(scheduler.depth(), 0);
}

}  // namespace
}  // namespace vicinity::session
