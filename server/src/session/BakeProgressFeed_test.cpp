#include "session/BakeProgressFeed.h"

#include <gtest/gtest.h>

#include <chrono>

#include "base/TestFiles.h"

namespace vicinity::session {
namespace {

std::int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

JobRequest request(std::uint64_t seed) {
  JobRequest r;
  r.scene = "s";
  r.scene_hash = 7;
  r.settings.seed = seed;
  return r;
}

TEST(BakeProgressFeed, ReportsActiveJobsEachPollAndEachEndedJobExactlyOnce) {
  testing::TempDir dir("progress-feed");
  JobStore store(dir.path());
  BakeProgressFeed feed(store);
  EXPECT_TRUE(feed.poll(now_ms()).empty());

  const Job a = store.submit(request(1)).job;
  const Job b = store.submit(request(2)).job;
  auto out = feed.poll(now_ms());
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].state(), "queued");

  ASSERT_EQ(store.claim_next()->id, a.id);
  store.update_progress(a.id, 0.25, 10, 1000);
  out = feed.poll(now_ms());
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].id(), a.id);  // running first
  EXPECT_EQ(out[0].state(), "running");
  EXPECT_DOUBLE_EQ(out[0].progress(), 0.25);
  EXPECT_EQ(out[0].rays(), 1000u);

  // b is cancelled while queued and a finishes, both between two polls: each is reported once
  // in its final state.
  store.cancel(b.id);
  store.update_progress(a.id, 1.0, 40, 4000);
  store.finish(a.id);
  out = feed.poll(now_ms());
  ASSERT_EQ(out.size(), 2u);
  // In the order they ended (b first, unless both ended in the same millisecond: then by submission).
  const v1::BakeProgress& ended_a = out[0].id() == a.id ? out[0] : out[1];
  const v1::BakeProgress& ended_b = out[0].id() == a.id ? out[1] : out[0];
  EXPECT_EQ(ended_b.id(), b.id);
  EXPECT_EQ(ended_b.state(), "cancelled");
  EXPECT_EQ(ended_a.id(), a.id);
  EXPECT_EQ(ended_a.state(), "done");
  EXPECT_DOUBLE_EQ(ended_a.progress(), 1.0);
  EXPECT_TRUE(feed.poll(now_ms()).empty());
}

TEST(BakeProgressFeed, AJobQueuedAndEndedBetweenPollsIsStillReported) {
  testing::TempDir dir("progress-feed");
  JobStore store(dir.path());
  BakeProgressFeed feed(store);
  feed.poll(now_ms());
  const Job a = store.submit(request(3)).job;
  store.claim_next();
  store.fail(a.id, "the scene is gone");
  const auto out = feed.poll(now_ms());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].state(), "failed");
  EXPECT_EQ(out[0].error(), "the scene is gone");
  EXPECT_LT(out[0].eta_s(), 0.0);
}

}  // namespace
}  // namespace vicinity::session
