// Session's side of a served series (catalog/StepCache.h, docs/SERVER.md "Series of timesteps"): SelectStep
// waits for the step on the step cache's loaders (the service thread never parses), shows it
// keeping the camera, crop, edges and shading, picks the step's baked textures, prefetches the
// next steps in the direction of travel, and says what it showed (StepShown).
#include "base/InputError.h"
#include "jobs/JobParams.h"
#include "session/Session.h"
#include "session/WelcomeMessage.h"

namespace vicinity::session {

v1::ServerMessage Session::welcome() const {
  return welcome_message(*scene_, textures_.get(), config_, hello_choice_.viewport, series_.get());
}

void Session::on_select_step(const v1::SelectStep& select, Clock::time_point now) {
  if (!series_ || !scene_->step)
    field_error("select_step.index", "scene '" + scene_->id + "' is not a series of timesteps");
  const std::size_t k = select.index();
  if (k >= series_->size()) field_error("select_step.index", "no step " + std::to_string(k) + ": " + steps_of(series_->series()));
  pending_step_ = k;  // replaces one not shown yet: only the newest is shown
  pending_since_ = now;
  // Steps in quick succession (play, scrubbing the slider) move the view as a camera does: their
  // INTERACTIVE frames are drafts, refined once the steps rest. A single step is shown final.
  const auto refine = std::chrono::microseconds(static_cast<std::int64_t>(config_.refine_delay_ms * 1000));
  if (last_step_request_ && now - *last_step_request_ < refine) last_motion_ = now;
  last_step_request_ = now;
  on_step_ready(now);
}

void Session::on_step_ready(Clock::time_point now) {
  if (!pending_step_ || !series_) return;
  const std::size_t k = *pending_step_;
  if (k >= series_->size()) {  // the series was listed again meanwhile (serve --follow) and is shorter
    pending_step_.reset();
    return send_error(v1::UNAVAILABLE, "select_step.index", "step " + std::to_string(k) + " is gone: the series has " +
                                                                std::to_string(series_->size()) + " steps now");
  }
  if (scene_->step && scene_->step->index == k) {
    pending_step_.reset();
    return show_step(scene_, 0, true);
  }
  if (const auto failure = series_->failure(k)) {
    pending_step_.reset();
    return send_error(v1::UNAVAILABLE, "select_step.index", "step " + std::to_string(k) + " does not load: " + *failure);
  }
  std::shared_ptr<const CatalogScene> step = series_->try_get(k);  // queues its load when it is not in memory
  if (!step) return;
  const bool prefetched = now == pending_since_;
  const double waited_ms = prefetched ? 0.0 : std::chrono::duration<double, std::milli>(Clock::now() - pending_since_).count();
  pending_step_.reset();
  show_step(std::move(step), waited_ms, prefetched);
}

std::shared_ptr<const SceneTextures> Session::step_textures() const {
  if (!context_.jobs) return nullptr;
  // The step's bake with the params of the textures shown before (a user stepping through a
  // range baked with some settings keeps them), else the live bake's, else the newest of any.
  const auto textures_of = [&](const std::optional<Job>& done) -> std::shared_ptr<const SceneTextures> {
    if (!done) return nullptr;
    try {
      return context_.scenes.bake_textures(*done);  // loaded at its first frame, on the render worker
    } catch (const InputError&) {
      return nullptr;  // its file went: as if there were none (a new bake can be asked for)
    }
  };
  if (textures_ && !textures_->bake_id().empty())
    if (const std::optional<Job> job = context_.jobs->get(textures_->bake_id()))
      if (auto t = textures_of(context_.jobs->find_done(job_key(scene_->hash, crop_key_, job->params)))) return t;
  if (context_.live)
    if (auto t = textures_of(context_.jobs->find_done(job_key(scene_->hash, crop_key_, canonical_params(config_.live.settings)))))
      return t;
  return textures_of(context_.jobs->find_done_for(scene_->hash, crop_key_));
}

void Session::show_step(std::shared_ptr<const CatalogScene> step, double waited_ms, bool prefetched) {
  const std::size_t previous = scene_->step ? scene_->step->index : 0;
  const bool changed = step.get() != scene_.get();
  if (changed) {
    supersede_render();
    scene_ = std::move(step);
    // The crop and the shading's attribute carry over: a series' steps have the same columns
    // (scene/Series.h leaves out steps that do not). A shading range left automatic follows
    // each step's own range (the renderer's auto range); an explicit one stays fixed.
    textures_ = step_textures();
  }
  const std::size_t index = scene_->step->index;
  series_->prefetch(series_->prefetch_after(index, previous), crop_);
  v1::ServerMessage m;
  v1::StepShown* shown = m.mutable_step_shown();
  set_step_summary(index, scene_->step->info, *shown->mutable_step());
  shown->mutable_step()->set_count(scene_->scene.size());
  shown->set_scene_id(scene_->id);
  set_scene_summary(*scene_, *shown->mutable_bounds(), *shown->mutable_attributes());
  set_texture_summary(textures_apply() ? textures_.get() : nullptr, *shown->mutable_textures());
  shown->set_load_ms(waited_ms);
  shown->set_prefetched(prefetched);
  send(m);
  if (!changed) return;
  report_ao();
  update_live_view();
  if (camera_) request(Work::frame);
}

}  // namespace vicinity::session
