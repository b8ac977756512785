#include "session/Session.h"

#include <cmath>

#include "base/InputError.h"
#include "session/WelcomeMessage.h"
#include "scene/SceneHash.h"

namespace vicinity::session {

namespace {

// Replies a client has not read yet; beyond this a client that floods bad messages without
// reading loses the oldest replies rather than growing the server's memory.
constexpr std::size_t kMaxControl = 64;

}  // namespace

Session::Session(std::uint64_t id, const SessionContext& context, std::shared_ptr<const CatalogScene> scene,
                 std::function<void()> wake)
    : id_(id), context_(context), config_(context.config), metrics_(context.metrics), wake_(std::move(wake)),
      scene_(std::move(scene)), textures_(scene_->textures), zstd_(config_.zstd_level) {
  crop_ = scene_->initial_crop;
  crop_key_ = describe(crop_);
  edges_.threshold = 1.0f;  // as `vicinity render`'s default
  series_ = context_.scenes.series_of(*scene_);
}

void Session::push(const std::string& serialized) {
  if (!hello_) return;
  if (control_.size() >= kMaxControl) control_.pop_front();
  control_.push_back(serialized);
}

void Session::send(const v1::ServerMessage& message) {
  if (control_.size() >= kMaxControl) control_.pop_front();
  control_.push_back(message.SerializeAsString());
}

void Session::send_error(v1::ErrorCode code, const std::string& field, const std::string& message) {
  v1::ServerMessage m;
  v1::Error* e = m.mutable_error();
  e->set_code(code);
  e->set_field(field);
  e->set_message(message);
  metrics_.errors_sent.fetch_add(1, std::memory_order_relaxed);
  send(m);
}

void Session::on_oversized(std::size_t bytes) {
  send_error(v1::TOO_LARGE, "", "message of " + std::to_string(bytes) + " bytes is larger than the server's limit of " +
                                    std::to_string(config_.max_message_bytes) + " bytes");
}

void Session::on_message(std::string_view bytes, Clock::time_point now) {
  metrics_.messages_received.fetch_add(1, std::memory_order_relaxed);
  if (bytes.size() > config_.max_message_bytes) return on_oversized(bytes.size());
  v1::ClientMessage message;
  if (!message.ParseFromArray(bytes.data(), static_cast<int>(bytes.size())))
    return send_error(v1::MALFORMED, "", "not a vicinity.v1.ClientMessage (protobuf parse failed)");
  try {
    handle(message, now);
  } catch (const InputError& e) {
    send_error(v1::INVALID_VALUE, e.where() ? e.where()->field : "", e.what());
  }
}

bool Session::textures_apply() const { return textures_ && textures_->crop_key() == crop_key_; }

void Session::report_ao() {
  // With live AO the crop's live bake takes over (its state goes with every frame).
  if (!shading_.ao || textures_apply() || context_.live) return;
  v1::ServerMessage m;
  v1::Status* status = m.mutable_status();
  status->set_text(textures_ ? "ao unavailable: the textures were baked for crop '" + textures_->crop_key() +
                                   "', this view's crop is '" + crop_key_ + "'"
                             : "ao unavailable: no baked textures for this scene (serve --textures, or a bake and UseTextures)");
  const auto field = [&](const char* key, const std::string& value) {
    v1::StatusField* f = status->add_fields();
    f->set_key(key);
    f->set_value(value);
  };
  field("ao", "unavailable");
  field("crop", crop_key_);
  field("textures_crop", textures_ ? textures_->crop_key() : "");
  send(m);
}

void Session::on_hello(const v1::Hello& hello) {
  if (hello.protocol_version() != kProtocolVersion) {
    send_error(v1::PROTOCOL_VERSION, "hello.protocol_version",
               "protocol version " + std::to_string(hello.protocol_version()) +
                   " is not supported: this server speaks version " + std::to_string(kProtocolVersion) +
                   " only; the connection will be closed");
    close_after_flush_ = true;
    return;
  }
  const HelloChoice choice = validate_hello(hello, config_);
  if (hello_ && (choice.viewport.width != hello_choice_.viewport.width || choice.viewport.height != hello_choice_.viewport.height))
    supersede_render();
  hello_choice_ = choice;
  const bool again = hello_;
  hello_ = true;
  send(welcome());
  if (again && camera_) request(Work::frame);
}

void Session::on_select_scene(const v1::SelectScene& select) {
  auto scene = context_.scenes.find(select.scene_id());
  if (!scene) field_error("select_scene.scene_id", "no scene '" + select.scene_id() + "' on this server (GET /api/v1/scenes)");
  scene_ = std::move(scene);
  series_ = context_.scenes.series_of(*scene_);
  pending_step_.reset();
  supersede_render();
  textures_ = scene_->textures;
  crop_ = scene_->initial_crop;
  crop_key_ = describe(crop_);
  shading_ = ShadingChoice{};  // the attribute and its range belonged to the old scene
  camera_.reset();             // the new Welcome's default camera frames the new scene
  draft_shown_ = false;
  rendered_ = false;
  update_live_view();
  send(welcome());
}

void Session::on_use_textures(const v1::UseTextures& use) {
  const std::string& id = use.bake_id();
  if (id.empty()) {
    textures_ = scene_->textures;
  } else {
    const std::optional<Job> job = context_.jobs ? context_.jobs->get(id) : std::nullopt;
    if (!job) field_error("use_textures.bake_id", "no bake job '" + id + "'");
    if (job->state != JobState::done)
      field_error("use_textures.bake_id", "bake job " + id + " is " + to_string(job->state) + ", not done");
    if (job->scene != scene_->id)
      field_error("use_textures.bake_id",
                  "bake job " + id + " is of scene '" + job->scene + "', this session shows '" + scene_->id + "'");
    try {
      textures_ = context_.scenes.bake_textures(*job);
    } catch (const InputError& e) {
      field_error("use_textures.bake_id", e.what());
    }
  }
  v1::ServerMessage m;
  set_texture_summary(textures_.get(), *m.mutable_textures());
  send(m);
  report_ao();
}

void Session::handle(const v1::ClientMessage& message, Clock::time_point now) {
  using K = v1::ClientMessage::KindCase;
  if (message.kind_case() == K::KIND_NOT_SET)
    return send_error(v1::UNKNOWN_MESSAGE, "kind", "empty or unknown message type (no known oneof field set)");
  if (message.kind_case() == K::kHello) return on_hello(message.hello());
  if (message.kind_case() == K::kPing) {
    v1::ServerMessage m;
    m.mutable_pong()->set_client_time(message.ping().client_time());
    m.mutable_pong()->set_server_time(std::chrono::duration<double>(now.time_since_epoch()).count());
    return send(m);
  }
  if (!hello_) return send_error(v1::NOT_READY, "hello", "send Hello first");

  Work work = Work::none;
  switch (message.kind_case()) {
    case K::kCamera: {
      camera_ = validate_camera(message.camera());
      camera_seq_ = message.camera().seq();
      last_camera_ = last_motion_ = now;
      ++cameras_received_;
      work = Work::frame;
      break;
    }
    case K::kCrop: {
      Crop crop = validate_crop(message.crop(), scene_->scene);
      if (!(crop == crop_)) supersede_render();
      crop_ = std::move(crop);
      crop_key_ = describe(crop_);
      // Back to the crop of the scene's own textures: they apply again.
      if (!textures_apply() && scene_->textures && scene_->textures->crop_key() == crop_key_) textures_ = scene_->textures;
      report_ao();
      work = Work::frame;
      break;
    }
    case K::kEdges: {
      const EdgeSettings e = validate_edges(message.edges());
      const bool changed = e.enabled != edges_.enabled || e.threshold != edges_.threshold || e.graded != edges_.graded ||
                           e.kernel != edges_.kernel;
      edges_ = e;
      if (changed) work = rendered_ ? Work::edges : Work::frame;
      break;
    }
    case K::kShading: {
      shading_ = validate_shading(message.shading(), scene_->scene);
      report_ao();
      work = Work::frame;
      break;
    }
    case K::kQuality: {
      const v1::Quality q = message.quality().quality();
      if (q != v1::INTERACTIVE && q != v1::STILL) field_error("quality.quality", "unknown quality " + std::to_string(q));
      quality_ = q;
      if (q == v1::STILL && draft_shown_) work = Work::frame;  // refine what is showing now
      break;
    }
    case K::kSelectScene:
      on_select_scene(message.select_scene());
      return;  // nothing to render until the client sends a camera for the new scene
    case K::kSelectStep:
      on_select_step(message.select_step(), now);
      return;  // the frame follows once the step is loaded (show_step)
    case K::kSnapshot:
      snapshot_requested_ = true;
      work = Work::frame;
      break;
    case K::kUseTextures: {
      on_use_textures(message.use_textures());
      if (shading_.ao) work = Work::frame;
      break;
    }
    default:
      return send_error(v1::UNKNOWN_MESSAGE, "kind", "unknown message type");
  }
  update_live_view();
  if (!camera_) return;  // nothing is rendered before the first Camera
  request(work);
}

void Session::request(Work work) {
  std::lock_guard lock(mutex_);
  const std::uint64_t coalesced = state_.counters().coalesced;
  state_.request(work);
  metrics_.requests_coalesced.fetch_add(state_.counters().coalesced - coalesced, std::memory_order_relaxed);
}

void Session::supersede_render() {
  std::lock_guard lock(mutex_);
  if (state_.in_flight()) cancel_render_ = true;
}

std::optional<RenderJob> Session::take_job(Clock::time_point now) {
  Work work;
  {
    std::lock_guard lock(mutex_);
    if (!state_.can_start()) return std::nullopt;
    work = state_.start();
    if (!closed.load()) cancel_render_ = false;  // none in flight: a cancel was for an earlier render
  }
  RenderJob job;
  job.work = work;
  job.camera = *camera_;
  job.camera_seq = camera_seq_;
  job.scene = scene_;
  job.crop = crop_;
  job.crop_key = crop_key_;
  job.settings.width = hello_choice_.viewport.width;
  job.settings.height = hello_choice_.viewport.height;
  job.settings.shading = shading_.shading;
  job.settings.edges = edges_;
  if (shading_.ao && !textures_apply() && live_view_) {
    if (auto result = live_view_->result()) {
      // The crop's live bake converged: its textures are those of the bake job it became.
      textures_ = std::move(result);
      live_converged_ = live_view_->status();
      v1::ServerMessage m;
      set_texture_summary(textures_.get(), *m.mutable_textures());
      send(m);
      // Its file may still be being written: watched until the job is done (no re-render, the
      // pixels are final; the next frame says it is saved).
      if (live_converged_->saving) live_saving_ = std::move(live_view_);
      live_view_.reset();
    }
  }
  if (shading_.ao && textures_apply()) {
    job.textures = textures_;
    // Frames of a converged live bake's textures keep saying so (100%, and the job it became).
    if (live_converged_ && live_converged_->bake_id == textures_->bake_id()) job.live_converged = live_converged_;
  } else if (shading_.ao && live_view_) {
    job.live = live_view_;
  }
  if (work == Work::frame) {
    // A draft while the view moves (INTERACTIVE, a camera message or a step of a play within the
    // refine delay).
    const double since_motion_ms = std::chrono::duration<double, std::milli>(now - last_motion_).count();
    const bool moving = quality_ == v1::INTERACTIVE && since_motion_ms < config_.refine_delay_ms && !snapshot_requested_;
    job.final = !moving;
    job.settings.reduce = moving && job.settings.width >= 2 && job.settings.height >= 2 ? 2 : 1;
    job.codec = moving ? hello_choice_.codec : v1::ZSTD_RGB;
    job.jpeg_quality = hello_choice_.jpeg_quality;
    job.frame_id = next_frame_id_++;
    if (cameras_framed_ != cameras_received_) job.camera_received = last_camera_;
    cameras_framed_ = cameras_received_;
    job.snapshot = snapshot_requested_;
    job.settings.keep_linear = snapshot_requested_;
    snapshot_requested_ = false;
    draft_shown_ = moving;
    rendered_ = true;
  }
  return job;
}

std::optional<std::chrono::microseconds> Session::refine_due(Clock::time_point now) const {
  if (!draft_shown_) return std::nullopt;
  const auto due = last_motion_ + std::chrono::microseconds(static_cast<std::int64_t>(config_.refine_delay_ms * 1000));
  return std::max(std::chrono::microseconds(1000), std::chrono::duration_cast<std::chrono::microseconds>(due - now));
}

void Session::on_timer(Clock::time_point now) {
  const double since_motion_ms = std::chrono::duration<double, std::milli>(now - last_motion_).count();
  if (!draft_shown_ || since_motion_ms < config_.refine_delay_ms) return;
  request(Work::frame);
  draft_shown_ = false;  // the request above renders final (the view rests); re-set if it moves again
}

std::optional<Session::Write> Session::next_write() {
  std::lock_guard lock(mutex_);
  Outgoing* o = state_.outgoing();
  const bool mid_message = o && o->offset > 0;
  if (!mid_message && !control_.empty()) return Write{control_.front(), true, true, true};
  if (!o) return std::nullopt;
  state_.begin_writing();
  const Outgoing::Fragment f = o->next();
  return Write{std::string_view(f.data, f.size), f.first, f.last, false};
}

void Session::wrote(const Write& w, Clock::time_point now) {
  metrics_.bytes_sent.fetch_add(w.data.size(), std::memory_order_relaxed);
  if (w.control) {
    control_.pop_front();
    return;
  }
  std::lock_guard lock(mutex_);
  Outgoing* o = state_.outgoing();
  if (!o) return;  // cannot happen: a non-control Write came from this output
  o->advance({w.data.data(), w.data.size(), w.first, w.last});
  if (o->done()) {
    (o->is_frame ? metrics_.frames_sent : metrics_.overlays_sent).fetch_add(1, std::memory_order_relaxed);
    if (o->is_frame) ++frames_sent_;
    if (o->camera_received)
      metrics_.motion_to_photon_ms.observe_ms(std::chrono::duration<double, std::milli>(now - *o->camera_received).count());
    state_.sent();
  }
}

bool Session::has_output() {
  if (!control_.empty()) return true;
  std::lock_guard lock(mutex_);
  return state_.has_output();
}

SessionCounters Session::counters() {
  std::lock_guard lock(mutex_);
  return state_.counters();
}

}  // namespace vicinity::session
