// Session's render worker side (Session.h): one RenderJob rendered into the frame and overlay
// messages it sends (BVH of the job's crop, textures or the crop's live bake, the renderer with
// its stop conditions, the codecs), and a failure turned into the Error the client gets.
#include <tbb/task_arena.h>

#include "base/InputError.h"
#include "codec/RowFilter.h"
#include "render/FrameExr.h"
#include "session/Session.h"

namespace vicinity::session {

namespace {

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

}  // namespace

std::string Session::overlay_message(std::uint64_t frame_id, int width, int height, const std::vector<std::uint8_t>* mask,
                                     double edges_ms) {
  v1::ServerMessage m;
  v1::EdgeOverlay* e = m.mutable_edge_overlay();
  e->set_frame_id(frame_id);
  e->set_edges_ms(edges_ms);
  if (mask) {
    e->set_width(static_cast<std::uint32_t>(width));
    e->set_height(static_cast<std::uint32_t>(height));
    const auto bytes = zstd_.encode_mask(*mask);
    e->set_payload(bytes.data(), bytes.size());
  }
  return m.SerializeAsString();
}

Outgoing Session::render_frame(const RenderJob& job) {
  const auto started = Clock::now();
  const std::string bvh_key = job.scene->id + "|" + job.crop_key;
  if (!bvh_ || bvh_key_ != bvh_key) {
    bvh_.reset();  // let the old crop's BVH go first if this session was its last user
    bvh_ = job.scene->bvhs.get(job.crop, job.crop_key);
    bvh_key_ = bvh_key;
  }
  RenderSettings settings = job.settings;
  std::string textures_error;
  if (job.textures) {
    try {
      settings.shading.textures = &job.textures->set(bvh_->size());  // a bake's are loaded here, once
    } catch (const InputError& e) {
      textures_error = e.what();  // rendered without them, and said so below
    }
  }
  std::shared_ptr<const LiveBake> live_bake;
  std::shared_ptr<const SceneTextures> live_result;  // converged since the job was taken
  if (job.live && !settings.shading.textures) {
    live_bake = job.live->bake();
    if (live_bake && live_bake->particles() == bvh_->size()) settings.shading.live_textures = &live_bake->textures();
    else live_bake.reset();
    if (!live_bake && (live_result = job.live->result())) settings.shading.textures = &live_result->set(bvh_->size());
    settings.keep_primitives = true;  // the bake's view hint
  }
  RenderStop stop;
  stop.cancel = &cancel_render_;
  stop.others_waiting = context_.renders_waiting;  // a long frame shares its workers with them
  if (config_.frame_deadline_ms > 0) {
    stop.deadline = started + std::chrono::microseconds(static_cast<std::int64_t>(config_.frame_deadline_ms * 1000));
    stop.deadline_ms = config_.frame_deadline_ms;
  }
  const Frame frame = renderer_.render(bvh_, job.camera, settings, stop);  // shading alone changed: no trace
  metrics_.render_ms.observe_ms(frame.timings.total_ms);
  last_render_ms_ = frame.timings.total_ms;
  last_frame_id_ = job.frame_id;
  last_width_ = frame.width;
  last_height_ = frame.height;

  const auto t0 = Clock::now();
  v1::ServerMessage m;
  v1::Frame* f = m.mutable_frame();
  f->set_frame_id(job.frame_id);
  f->set_camera_seq(job.camera_seq);
  if (job.scene->step) f->set_step(static_cast<std::uint32_t>(job.scene->step->index));
  f->set_width(static_cast<std::uint32_t>(frame.width));
  f->set_height(static_cast<std::uint32_t>(frame.height));
  f->set_reduce(static_cast<std::uint32_t>(settings.reduce));
  f->set_final(job.final);
  f->set_codec(job.codec);
  if (job.live) set_live_ao(job, frame, live_bake.get(), *f);
  else if (job.live_converged) set_live_ao(*job.live_converged, 1.0, 1.0, *f);
  std::span<const std::uint8_t> payload;
  if (job.codec == v1::JPEG) {
    payload = jpeg_.encode(frame.rgb, frame.width, frame.height, job.jpeg_quality);
  } else {
    f->set_filter(static_cast<std::uint32_t>(kDefaultFrameFilter));
    payload = zstd_.encode_rgb(frame.rgb, frame.width, frame.height, kDefaultFrameFilter);
  }
  f->set_payload(payload.data(), payload.size());
  Outgoing out;
  out.is_frame = true;
  out.camera_received = job.camera_received;
  if (!textures_error.empty()) {
    v1::ServerMessage e;
    e.mutable_error()->set_code(v1::UNAVAILABLE);
    e.mutable_error()->set_field("use_textures.bake_id");
    e.mutable_error()->set_message("ao unavailable: " + textures_error);
    out.messages.push_back(e.SerializeAsString());
  }
  std::string overlay;
  if (job.settings.edges.enabled)
    overlay = overlay_message(job.frame_id, frame.width, frame.height, &frame.edges, frame.timings.edges_ms);
  const double encode_ms = ms_since(t0);
  metrics_.encode_ms.observe_ms(encode_ms);
  v1::Timings* t = f->mutable_timings();
  t->set_trace_ms(frame.timings.trace_ms);
  t->set_shade_ms(frame.timings.shade_ms);
  t->set_edges_ms(frame.timings.edges_ms);
  t->set_render_ms(frame.timings.total_ms);
  t->set_encode_ms(encode_ms);
  out.messages.push_back(m.SerializeAsString());
  if (!overlay.empty()) out.messages.push_back(std::move(overlay));
  if (job.snapshot) {
    v1::ServerMessage s;
    v1::SnapshotFile* file = s.mutable_snapshot_file();
    file->set_frame_id(job.frame_id);
    file->set_filename("vicinity-" + job.scene->id + "-" + std::to_string(job.frame_id) + ".exr");
    file->set_media_type("image/x-exr");
    file->set_data(encode_frame_exr(frame));
    out.messages.push_back(s.SerializeAsString());
  }
  return out;
}

Outgoing Session::render_overlay(const RenderJob& job) {
  Outgoing out;
  if (!job.settings.edges.enabled) {
    out.messages.push_back(overlay_message(last_frame_id_, 0, 0, nullptr, 0));
    return out;
  }
  const auto t0 = Clock::now();
  const std::vector<std::uint8_t> mask = renderer_.edges(job.settings.edges);
  const double edges_ms = ms_since(t0);
  // A stopped frame (cancelled, past its deadline) left no depth of the frame on screen: no edges.
  if (mask.size() != static_cast<std::size_t>(last_width_) * static_cast<std::size_t>(last_height_)) {
    out.messages.push_back(overlay_message(last_frame_id_, 0, 0, nullptr, 0));
    return out;
  }
  out.messages.push_back(overlay_message(last_frame_id_, last_width_, last_height_, &mask, edges_ms));
  return out;
}

void Session::run(const RenderJob& job) {
  std::optional<Outgoing> out;
  if (!closed.load()) {
    const auto fail = [&](v1::ErrorCode code, const std::string& field, const std::string& text) {
      v1::ServerMessage m;
      m.mutable_error()->set_code(code);
      m.mutable_error()->set_field(field);
      m.mutable_error()->set_message(text);
      metrics_.errors_sent.fetch_add(1, std::memory_order_relaxed);
      out.emplace();
      out->messages.push_back(m.SerializeAsString());
    };
    try {
      // Isolated: while Renderer::render waits for its parallel_for this thread must not pick
      // up another session's job (it would run inside this one's, holding its state).
      tbb::this_task_arena::isolate([&] { out = job.work == Work::edges ? render_overlay(job) : render_frame(job); });
    } catch (const InputError& e) {
      fail(v1::INVALID_VALUE, e.where() ? e.where()->field : "", e.what());
    } catch (const RenderStopped& e) {
      // Cancelled: a newer request replaces it (or the session closed), nothing to say.
      // Past the deadline: the client learns why no frame came, and the worker is free.
      if (e.reason() == RenderStopped::Reason::deadline) fail(v1::RENDER_FAILED, "", e.what());
      metrics_.renders_stopped.fetch_add(1, std::memory_order_relaxed);
    } catch (const std::exception& e) {
      fail(v1::RENDER_FAILED, "", std::string("render failed: ") + e.what());
    }
  }
  {
    std::lock_guard lock(mutex_);
    const std::uint64_t dropped = state_.counters().dropped;
    state_.finish(std::move(out));
    metrics_.frames_dropped.fetch_add(state_.counters().dropped - dropped, std::memory_order_relaxed);
  }
  if (!closed.load()) wake_();
}

}  // namespace vicinity::session
