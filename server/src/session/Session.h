// Session: one WebSocket client's view of one of the server's scenes: the scene (a series' step,
// switched by SelectStep) and the textures it shades with (switched by SelectScene and UseTextures), its viewport, camera, crop, edges,
// shading, quality and codec choice, its own Renderer (which caches the depth buffer, so a threshold-only
// change re-runs only the edge filter) and encoders, and the SessionState that schedules it.
//
// Threads: the service thread calls everything except run(), which one render worker calls for
// the job take_job() handed out (never two at once: SessionState allows one render in flight).
// The worker owns the Renderer, encoders and BVH reference while it runs; the two threads share
// only SessionState, under mutex_. The Server holds Sessions by shared_ptr and so does a job in
// flight, so a session whose socket closed mid-render is freed when the render ends (`closed`
// tells the worker not to bother). No lws here: a finished render calls `wake`, which the Server
// makes lws_cancel_service().
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include "codec/JpegCodec.h"
#include "codec/ZstdCodec.h"
#include "catalog/SceneCatalog.h"
#include "catalog/StepCache.h"
#include "jobs/JobStore.h"
#include "live/LiveBakeService.h"
#include "live/ViewCoverage.h"
#include "session/Metrics.h"
#include "session/MessageValidation.h"
#include "session/SessionConfig.h"
#include "session/SessionState.h"
#include "render/Renderer.h"
#include "vicinity.pb.h"

namespace vicinity::session {

using Clock = std::chrono::steady_clock;

// What every session of a server shares; the Server owns it and outlives its sessions.
struct SessionContext {
  SceneCatalog& scenes;
  JobStore* jobs;  // bake jobs, for UseTextures; null: none (unit tests)
  const SessionConfig& config;
  Metrics& metrics;
  LiveBakeService* live = nullptr;  // live AO of crops without baked textures; null: off
  const std::atomic<int>* renders_waiting = nullptr;  // submitted renders not started yet; null: none (unit tests)
};

// What one render does: a snapshot of the session's state when it started, so later messages
// never race with a render in progress.
struct RenderJob {
  Work work = Work::none;
  std::uint64_t frame_id = 0, camera_seq = 0;
  CameraParams camera;
  RenderSettings settings;
  std::shared_ptr<const CatalogScene> scene;
  Crop crop;
  std::string crop_key;
  std::shared_ptr<const SceneTextures> textures;  // attach these (they match crop_key); null: none
  std::shared_ptr<LiveView> live;                 // else the crop's live bake (AO on, no textures)
  std::optional<LiveStatus> live_converged;       // `textures` are the crop's converged live bake: its state
  v1::Codec codec = v1::ZSTD_RGB;
  int jpeg_quality = 85;
  bool final = true;  // full resolution and lossless
  bool snapshot = false;  // also send the frame as an OpenEXR SnapshotFile
  // Set when this frame is the first to show its camera: when that camera message arrived.
  std::optional<Clock::time_point> camera_received;
};

class Session {
 public:
  Session(std::uint64_t id, const SessionContext& context, std::shared_ptr<const CatalogScene> scene,
          std::function<void()> wake);

  // ---- service thread ----
  // One complete client message. Replies (Welcome, Error, Status, Pong) are queued; changes
  // update the state and request work.
  void on_message(std::string_view bytes, Clock::time_point now);
  // A message longer than the limit (its bytes were discarded).
  void on_oversized(std::size_t bytes);
  // The job to submit, if a render may start now (marks it in flight).
  std::optional<RenderJob> take_job(Clock::time_point now);
  // INTERACTIVE refinement: when a draft is showing, how long until the camera has rested
  // refine_delay_ms; nullopt when nothing waits for refinement.
  std::optional<std::chrono::microseconds> refine_due(Clock::time_point now) const;
  // The refinement timer fired: requests the lossless frame when the camera has rested.
  void on_timer(Clock::time_point now);
  // The live bakes made progress (or anything else woke the loop): re-render this view if its
  // crop's live textures improved where the last frame was still waiting for them.
  void on_live_progress(Clock::time_point now);
  // A step load finished (or anything else woke the loop): shows the step SelectStep asked for
  // once it is in memory, or reports why it did not load.
  void on_step_ready(Clock::time_point now);

  // A message for every session (BakeProgress), queued once this one has had its Welcome.
  void push(const std::string& serialized);

  // The next WebSocket message fragment to write, if any: control replies go between messages,
  // frames and overlays in fragments of at most kFragmentBytes.
  struct Write {
    std::string_view data;
    bool first = true, last = true;
    bool control = false;
  };
  std::optional<Write> next_write();
  // The Write from next_write() was handed to lws (at `now`, for the motion-to-photon histogram).
  void wrote(const Write& w, Clock::time_point now = Clock::now());
  bool has_output();
  // Close once the control queue is flushed (protocol version mismatch).
  bool close_after_flush() const { return close_after_flush_; }
  bool flushed() const { return control_.empty(); }

  // ---- render worker ----
  void run(const RenderJob& job);

  std::uint64_t id() const { return id_; }
  SessionCounters counters();
  // Frames (not overlays) completely handed to lws, and when the session opened (GET /metrics).
  std::uint64_t frames_sent() const { return frames_sent_; }
  Clock::time_point opened() const { return opened_; }
  std::atomic<bool> closed{false};
  // Service thread (socket closed) or shutdown: marks the session closed and stops its render.
  void close() {
    closed = true;
    cancel_render_ = true;
  }

 private:
  void send(const v1::ServerMessage& message);  // control queue
  void send_error(v1::ErrorCode code, const std::string& field, const std::string& message);
  void handle(const v1::ClientMessage& message, Clock::time_point now);
  void request(Work work);
  void supersede_render();  // a request that makes the render in flight useless: cancel it
  void on_hello(const v1::Hello& hello);
  void on_select_scene(const v1::SelectScene& select);
  void on_use_textures(const v1::UseTextures& use);
  v1::ServerMessage welcome() const;
  // Series (SessionSteps.cpp).
  void on_select_step(const v1::SelectStep& select, Clock::time_point now);
  void show_step(std::shared_ptr<const CatalogScene> step, double waited_ms, bool prefetched);
  std::shared_ptr<const SceneTextures> step_textures() const;
  bool textures_apply() const;
  void report_ao();
  void update_live_view();  // attach to the crop's live bake when AO needs it, drop it when not
  void report_live_unavailable(const LiveStatus& status);
  void set_live_ao(const RenderJob& job, const Frame& frame, const LiveBake* bake, v1::Frame& f);
  static void set_live_ao(const LiveStatus& status, double visible_converged, double visible_estimated, v1::Frame& f);
  Outgoing render_frame(const RenderJob& job);
  Outgoing render_overlay(const RenderJob& job);
  std::string overlay_message(std::uint64_t frame_id, int width, int height, const std::vector<std::uint8_t>* mask,
                              double edges_ms);

  const std::uint64_t id_;
  SessionContext context_;
  const SessionConfig& config_;
  Metrics& metrics_;
  std::function<void()> wake_;

  // Service thread only: the state the next render will show.
  bool hello_ = false;
  bool close_after_flush_ = false;
  std::shared_ptr<const CatalogScene> scene_;
  std::shared_ptr<const SceneTextures> textures_;  // the scene's own, or a bake's (UseTextures)
  std::shared_ptr<StepCache> series_;              // the series scene_ is a step of; null: a single scene
  std::optional<std::size_t> pending_step_;        // asked for by SelectStep, not in memory yet
  Clock::time_point pending_since_{};
  HelloChoice hello_choice_;
  std::optional<CameraParams> camera_;
  std::uint64_t camera_seq_ = 0;
  Crop crop_;
  std::string crop_key_;
  EdgeSettings edges_;
  ShadingChoice shading_;
  v1::Quality quality_ = v1::INTERACTIVE;
  Clock::time_point last_camera_{};  // when the newest Camera arrived (motion-to-photon)
  // When the view last moved: a Camera, or a step asked for within the refine delay of the one
  // before (a play or a scrub). INTERACTIVE frames are drafts until it rests refine_delay_ms.
  Clock::time_point last_motion_{};
  std::optional<Clock::time_point> last_step_request_;
  bool draft_shown_ = false;  // the last frame started was reduced or lossy
  bool rendered_ = false;     // a frame was started: the Renderer will have a depth buffer
  bool snapshot_requested_ = false;  // the next frame also goes out as an OpenEXR file
  std::uint64_t next_frame_id_ = 1;
  std::uint64_t cameras_received_ = 0, cameras_framed_ = 0;  // Camera messages; the newest one a frame showed
  std::uint64_t frames_sent_ = 0;
  const Clock::time_point opened_ = Clock::now();
  std::deque<std::string> control_;  // small replies, bounded (kMaxControl)
  std::shared_ptr<LiveView> live_view_;          // the crop's live bake, while AO waits for it
  const CatalogScene* live_scene_ = nullptr;     // the scene live_view_ is of
  std::uint64_t live_version_checked_ = 0;      // the live bake's version on_live_progress last acted on
  Clock::time_point last_live_refresh_{};
  std::uint64_t live_milestones_seen_ = 0;
  bool live_unavailable_reported_ = false;
  std::optional<LiveStatus> live_converged_;     // of the live bake whose result textures_ holds
  std::shared_ptr<LiveView> live_saving_;        // that live bake while its file is written

  // Shared with the render worker.
  // Set by a request that makes the render in flight useless (crop, scene, viewport) and by
  // close(); the Renderer checks it per tile. Cleared when the next job is taken (none in flight).
  std::atomic<bool> cancel_render_{false};
  std::mutex mutex_;
  SessionState state_;
  // Written by the render worker, read by the service thread: whether the last live frame still
  // waited for textures of visible particles, and how long it took to render.
  std::atomic<bool> live_waiting_{false};
  std::atomic<double> last_render_ms_{0.0};

  // Render worker only (one job at a time).
  Renderer renderer_;
  ZstdEncoder zstd_;
  JpegEncoder jpeg_;
  std::shared_ptr<const SphereBvh> bvh_;
  std::string bvh_key_;  // scene id and crop
  std::uint64_t last_frame_id_ = 0;
  int last_width_ = 0, last_height_ = 0;
  ViewCoverage coverage_;
};

}  // namespace vicinity::session
