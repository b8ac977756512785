// Session's side of live AO (live/LiveBakeService.h, docs/LIVE_AO.md): attaching to the crop's
// live bake when AO needs it, re-rendering as its textures improve where the view still waits
// for them, saying when it is unavailable, and each frame's LiveAo with the view's hint.
#include "session/Session.h"

namespace vicinity::session {

void Session::update_live_view() {
  const bool wanted = context_.live && hello_ && camera_ && shading_.ao && !textures_apply();
  if (!wanted) {
    live_view_.reset();  // no live bake for a view that does not show AO (or has textures)
    return;
  }
  if (live_view_ && live_scene_ == scene_.get() && live_view_->crop_key() == crop_key_) return;
  live_view_ = context_.live->attach(scene_, crop_, crop_key_, camera_->eye - scene_->scene.origin());
  live_scene_ = scene_.get();
  live_version_checked_ = 0;
  live_milestones_seen_ = 0;
  live_unavailable_reported_ = false;
  live_waiting_ = true;
}

void Session::report_live_unavailable(const LiveStatus& status) {
  live_unavailable_reported_ = true;
  v1::ServerMessage m;
  v1::Status* s = m.mutable_status();
  s->set_text(status.message);
  const auto field = [&](const char* key, const std::string& value) {
    v1::StatusField* f = s->add_fields();
    f->set_key(key);
    f->set_value(value);
  };
  field("ao", "unavailable");
  field("live_ao", to_string(status.state));
  field("crop", crop_key_);
  send(m);
}

void Session::on_live_progress(Clock::time_point now) {
  if (live_saving_) {
    const LiveStatus saved = live_saving_->status();
    if (!saved.saving) {
      if (live_converged_ && live_converged_->bake_id == saved.bake_id) live_converged_ = saved;
      live_saving_.reset();
    }
  }
  if (!live_view_ || !camera_) return;
  const std::uint64_t version = live_view_->version();
  if (version == live_version_checked_) return;
  const LiveStatus status = live_view_->status();
  if (status.state == LiveStatus::State::unavailable) {
    live_version_checked_ = version;
    if (live_unavailable_reported_) return;
    report_live_unavailable(status);
    request(Work::frame);  // once: its LiveAo says so
    return;
  }
  const bool converged = status.state == LiveStatus::State::converged;
  // A view whose visible particles all have their full textures would show the same pixels.
  if (!converged && !live_waiting_.load()) {
    live_version_checked_ = version;
    return;
  }
  // At most every notify interval, and at most a fifth of the time spent rendering (but at once
  // when the visible particles got all their estimates or textures); too soon:
  // looked at again at the next wake (the bake notifies while it works).
  const auto gap = std::chrono::duration<double, std::milli>(
      std::max<double>(static_cast<double>(context_.live->config().notify_interval.count()), 4.0 * last_render_ms_.load()));
  const bool milestone = status.milestones != live_milestones_seen_;  // shown at once
  if (!converged && !milestone && now - last_live_refresh_ < gap) return;
  live_milestones_seen_ = status.milestones;
  last_live_refresh_ = now;
  live_version_checked_ = version;
  request(Work::frame);
}

void Session::set_live_ao(const RenderJob& job, const Frame& frame, const LiveBake* bake, v1::Frame& f) {
  coverage_.measure(frame, bvh_->size(), bake ? &bake->textures() : nullptr);
  job.live->hint(coverage_.hint(frame, job.camera.eye - job.scene->scene.origin()));
  const LiveStatus status = job.live->status();
  const bool converged = status.state == LiveStatus::State::converged;
  set_live_ao(status, converged ? 1.0 : bake ? coverage_.converged() : 0.0, converged ? 1.0 : bake ? coverage_.estimated() : 0.0, f);
  const bool baking = status.state == LiveStatus::State::starting || status.state == LiveStatus::State::baking;
  live_waiting_ = baking && (!bake || coverage_.converged() < 1.0);
}

void Session::set_live_ao(const LiveStatus& status, double visible_converged, double visible_estimated, v1::Frame& f) {
  v1::LiveAo* live = f.mutable_live_ao();
  live->set_state(to_string(status.state));
  live->set_visible_converged(visible_converged);
  live->set_visible_estimated(visible_estimated);
  live->set_particles(status.particles);
  live->set_converged(status.full);
  live->set_seconds(status.seconds);
  live->set_bake_id(status.bake_id);
  live->set_message(status.message);
  live->set_reused(status.reused);
  live->set_provisional(status.provisional);
}

}  // namespace vicinity::session
