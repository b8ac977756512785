// BakeProgressFeed: turns the job store's state into the BakeProgress messages every session is
// pushed (proto/vicinity.proto): at each poll one message per queued or running job, and one
// (exactly one) for each job that ended (done, failed, cancelled) since the previous poll, even
// one that was queued and finished between two polls. Reads only the active jobs and the few
// that just ended (an index on finished_ms): a poll costs the same with a million old jobs.
// Not thread-safe: one poller (the server's progress thread).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "jobs/JobStore.h"
#include "vicinity.pb.h"

namespace vicinity::session {

v1::BakeProgress bake_progress(const Job& job, std::int64_t now_ms);

class BakeProgressFeed {
 public:
  explicit BakeProgressFeed(JobStore& store) : store_(store) {}
  std::vector<v1::BakeProgress> poll(std::int64_t now_ms);

 private:
  JobStore& store_;
  std::optional<std::int64_t> last_poll_ms_;
  std::map<std::string, std::int64_t> reported_;  // ended jobs already reported -> finished_ms
};

}  // namespace vicinity::session
