#include "session/BakeProgressFeed.h"

#include "api/JsonBodies.h"

namespace vicinity::session {

v1::BakeProgress bake_progress(const Job& job, std::int64_t now_ms) {
  const api::JobRates rates = api::job_rates(job, now_ms);
  v1::BakeProgress p;
  p.set_id(job.id);
  p.set_scene(job.scene);
  p.set_crop(job.crop);
  p.set_state(to_string(job.state));
  p.set_progress(job.progress);
  p.set_particles_done(job.particles_done);
  p.set_rays(job.rays);
  p.set_rays_per_second(rates.rays_per_second);
  p.set_eta_s(rates.eta_s);
  p.set_error(job.error);
  return p;
}

std::vector<v1::BakeProgress> BakeProgressFeed::poll(std::int64_t now_ms) {
  std::vector<v1::BakeProgress> out;
  // A job's finished_ms is taken just before its transaction commits, so a job can become
  // visible with a finished_ms slightly before the previous poll: look back a margin, and
  // remember what was reported so nothing is reported twice.
  constexpr std::int64_t kCommitMarginMs = 2000;
  if (last_poll_ms_) {
    for (const Job& job : store_.finished_since(*last_poll_ms_ - kCommitMarginMs))
      if (reported_.emplace(job.id, job.finished_ms.value_or(now_ms)).second) out.push_back(bake_progress(job, now_ms));
  }
  for (auto it = reported_.begin(); it != reported_.end();)
    it = it->second < now_ms - 2 * kCommitMarginMs ? reported_.erase(it) : std::next(it);
  for (const JobState state : {JobState::running, JobState::queued})
    for (const Job& job : store_.list(state)) out.push_back(bake_progress(job, now_ms));
  last_poll_ms_ = now_ms;
  return out;
}

}  // namespace vicinity::session
