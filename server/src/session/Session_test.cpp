#include "session/Session.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "base/TestFiles.h"
#include "imageio/ImageIO.h"
#include "scene/Generators.h"
#include "scene/SceneStats.h"

namespace vicinity::session {
namespace {

// A Session driven as the Server drives it, without sockets: messages in, jobs run inline,
// writes taken from next_write().
class SessionTest : public ::testing::Test {
 protected:
  SessionTest()
      : catalog_(device_, {}),
        served_(add_scene(catalog_)),
        scene_(served_->scene),
        session_(1, SessionContext{catalog_, nullptr, config_, metrics_}, served_, [this] { ++wakes_; }) {}

  static std::shared_ptr<const CatalogScene> add_scene(SceneCatalog& catalog) {
    auto scene = catalog.make("fireball.ply", make_scene(), Crop{});
    catalog.add(scene);
    return scene;
  }

  static Scene make_scene() {
    GeneratorParams p;
    p.count = 2000;
    return generate(GeneratorKind::Fireball, p);
  }

  void send(const v1::ClientMessage& m) { session_.on_message(m.SerializeAsString(), now_); }
  void hello(int w, int h, std::uint32_t version = kProtocolVersion) {
    v1::ClientMessage m;
    m.mutable_hello()->set_protocol_version(version);
    m.mutable_hello()->set_viewport_width(static_cast<std::uint32_t>(w));
    m.mutable_hello()->set_viewport_height(static_cast<std::uint32_t>(h));
    send(m);
  }
  void camera(std::uint64_t seq) {
    v1::ClientMessage m;
    m.mutable_camera()->set_seq(seq);
    m.mutable_camera()->mutable_eye()->set_y(-3);
    m.mutable_camera()->mutable_target();
    m.mutable_camera()->set_fov_deg(40);
    send(m);
  }
  void still() {
    v1::ClientMessage m;
    m.mutable_quality()->set_quality(v1::STILL);
    send(m);
  }
  void edges(double threshold) {
    v1::ClientMessage m;
    m.mutable_edges()->set_enabled(true);
    m.mutable_edges()->set_threshold(threshold);
    send(m);
  }
  // Runs the job that may start now, if any; returns its work.
  Work render() {
    const auto job = session_.take_job(now_);
    if (!job) return Work::none;
    session_.run(*job);
    return job->work;
  }
  // Everything written until nothing is left, as whole messages.
  std::vector<v1::ServerMessage> drain() {
    std::vector<v1::ServerMessage> out;
    std::string message;
    while (const auto w = session_.next_write()) {
      message.append(w->data);
      session_.wrote(*w, now_);
      if (w->last) {
        out.emplace_back().ParseFromString(message);
        message.clear();
      }
    }
    return out;
  }

  EmbreeDevice device_;
  SceneCatalog catalog_;
  std::shared_ptr<const CatalogScene> served_;
  const Scene& scene_;
  SessionConfig config_;
  Metrics metrics_;
  int wakes_ = 0;
  Clock::time_point now_ = Clock::now();
  Session session_;
};

TEST_F(SessionTest, ASnapshotIsTheFullResolutionFrameAsOpenExrWithDepth) {
  hello(64, 48);
  camera(1);
  render();  // an INTERACTIVE draft while the camera moves
  drain();
  v1::ClientMessage m;
  m.mutable_snapshot();
  send(m);
  EXPECT_EQ(render(), Work::frame);
  const auto out = drain();
  ASSERT_EQ(out.size(), 2u);
  ASSERT_EQ(out[0].kind_case(), v1::ServerMessage::kFrame);
  EXPECT_EQ(out[0].frame().width(), 64u);  // not the half-size draft: a snapshot is full resolution
  EXPECT_TRUE(out[0].frame().final());
  ASSERT_EQ(out[1].kind_case(), v1::ServerMessage::kSnapshotFile);
  const v1::SnapshotFile& file = out[1].snapshot_file();
  EXPECT_EQ(file.frame_id(), out[0].frame().frame_id());
  EXPECT_EQ(file.media_type(), "image/x-exr");
  // A stock reader opens it: R, G, B and Z, with the scene's depth at the centre and +inf in a corner.
  testing::TempDir dir("session-snapshot");
  const std::string path = (dir.path() / file.filename()).string();
  std::ofstream(path, std::ios::binary) << file.data();
  const FloatImage image = read_exr(path);
  EXPECT_EQ(image.width, 64);
  EXPECT_EQ(image.height, 48);
  std::vector<std::string> names;
  const std::vector<float>* depth = nullptr;
  for (const auto& [name, values] : image.channels) {
    names.push_back(name);
    if (name == "Z") depth = &values;
  }
  EXPECT_EQ(names, (std::vector<std::string>{"B", "G", "R", "Z"}));
  ASSERT_NE(depth, nullptr);
  const float centre = (*depth)[24 * 64 + 32];
  EXPECT_GT(centre, 1.5f);  // the camera is 3 from the ball's centre, the ball's radius about 1
  EXPECT_LT(centre, 3.f);
  EXPECT_TRUE(std::isinf((*depth)[0]));
  // The next frame is an ordinary one again.
  camera(2);
  render();
  for (const auto& message : drain()) EXPECT_NE(message.kind_case(), v1::ServerMessage::kSnapshotFile);
}

// A crop that arrives while a render is in flight cancels it: that render sends nothing, and
// the next one shows the new crop. A camera alone does not cancel (it coalesces).
TEST_F(SessionTest, ANewCropCancelsTheRenderInFlightAndACameraDoesNot) {
  hello(64, 48);
  still();
  camera(1);
  drain();
  auto job = session_.take_job(now_);
  ASSERT_TRUE(job);
  camera(2);  // in flight: pending, coalesces
  session_.run(*job);
  auto out = drain();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].frame().camera_seq(), 1u);
  EXPECT_EQ(metrics_.renders_stopped.load(), 0u);

  job = session_.take_job(now_);
  ASSERT_TRUE(job);
  v1::ClientMessage crop;
  crop.mutable_crop()->mutable_box()->mutable_min()->set_x(5);  // beyond the ball: nothing selected
  crop.mutable_crop()->mutable_box()->mutable_min()->set_y(5);
  crop.mutable_crop()->mutable_box()->mutable_min()->set_z(5);
  crop.mutable_crop()->mutable_box()->mutable_max()->set_x(6);
  crop.mutable_crop()->mutable_box()->mutable_max()->set_y(6);
  crop.mutable_crop()->mutable_box()->mutable_max()->set_z(6);
  send(crop);
  session_.run(*job);  // the old crop's render: cancelled before its first tile
  EXPECT_EQ(metrics_.renders_stopped.load(), 1u);
  EXPECT_TRUE(drain().empty());
  EXPECT_EQ(render(), Work::frame);  // the new crop's
  out = drain();
  ASSERT_EQ(out.size(), 1u);
  ASSERT_EQ(out[0].kind_case(), v1::ServerMessage::kFrame);
  EXPECT_EQ(out[0].frame().camera_seq(), 2u);
  EXPECT_EQ(metrics_.renders_stopped.load(), 1u);
}

// A frame past the deadline fails with RENDER_FAILED naming it; the session renders on.
TEST_F(SessionTest, AFramePastItsDeadlineIsAnErrorAndTheSessionGoesOn) {
  config_.frame_deadline_ms = 1e-6;  // any frame is past it before its first tile
  hello(64, 48);
  still();
  camera(1);
  drain();
  EXPECT_EQ(render(), Work::frame);
  auto out = drain();
  ASSERT_EQ(out.size(), 1u);
  ASSERT_EQ(out[0].kind_case(), v1::ServerMessage::kError);
  EXPECT_EQ(out[0].error().code(), v1::RENDER_FAILED);
  EXPECT_EQ(out[0].error().message(), "frame exceeded the 1e-09 s deadline");
  config_.frame_deadline_ms = 10000;
  camera(2);
  EXPECT_EQ(render(), Work::frame);
  out = drain();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].frame().camera_seq(), 2u);
}

TEST_F(SessionTest, HelloGetsWelcomeAndNothingRendersBeforeACamera) {
  hello(64, 48);
  const auto out = drain();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].kind_case(), v1::ServerMessage::kWelcome);
  EXPECT_EQ(out[0].welcome().count(), scene_.size());
  EXPECT_EQ(render(), Work::none);
}

TEST_F(SessionTest, CamerasCoalesceIntoTheNewest) {
  hello(64, 48);
  still();
  drain();
  for (std::uint64_t seq = 1; seq <= 5; ++seq) camera(seq);
  EXPECT_EQ(render(), Work::frame);
  EXPECT_EQ(wakes_, 1);
  const auto out = drain();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].frame().camera_seq(), 5u);
  EXPECT_EQ(out[0].frame().width(), 64u);
  EXPECT_TRUE(out[0].frame().final());
  EXPECT_EQ(session_.counters().coalesced, 4u);
  EXPECT_EQ(render(), Work::none);
}

TEST_F(SessionTest, NoRenderWhileTheFrameWaitsForTheSocket) {
  hello(64, 48);
  still();
  drain();
  camera(1);
  EXPECT_EQ(render(), Work::frame);
  camera(2);
  EXPECT_EQ(render(), Work::none);  // frame 1 not written yet
  drain();
  EXPECT_EQ(render(), Work::frame);
}

TEST_F(SessionTest, ThresholdOnlyChangeRendersOnlyTheOverlay) {
  hello(64, 48);
  still();
  edges(1);
  drain();
  camera(1);
  render();
  auto out = drain();
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].kind_case(), v1::ServerMessage::kFrame);
  EXPECT_EQ(out[1].kind_case(), v1::ServerMessage::kEdgeOverlay);
  edges(3);
  EXPECT_EQ(render(), Work::edges);
  out = drain();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].kind_case(), v1::ServerMessage::kEdgeOverlay);
  EXPECT_EQ(out[0].edge_overlay().frame_id(), 1u);
  edges(3);  // unchanged: nothing to do
  EXPECT_EQ(render(), Work::none);
}

TEST_F(SessionTest, InteractiveDraftThenRefinementWhenTheCameraRests) {
  hello(64, 48);
  drain();
  camera(1);
  EXPECT_EQ(render(), Work::frame);
  auto out = drain();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].frame().reduce(), 2u);
  EXPECT_FALSE(out[0].frame().final());
  ASSERT_TRUE(session_.refine_due(now_));
  session_.on_timer(now_ + std::chrono::milliseconds(10));  // too early
  EXPECT_EQ(render(), Work::none);
  now_ += std::chrono::milliseconds(200);
  session_.on_timer(now_);
  EXPECT_EQ(render(), Work::frame);
  out = drain();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].frame().reduce(), 1u);
  EXPECT_TRUE(out[0].frame().final());
  EXPECT_FALSE(session_.refine_due(now_));
}

TEST_F(SessionTest, MotionToPhotonCountsEachCameraOnceFromReceiptToTheLastFragment) {
  hello(64, 48);
  drain();
  camera(1);  // received at now_
  render();
  now_ += std::chrono::milliseconds(30);
  drain();  // its draft's last fragment goes out 30 ms later
  EXPECT_EQ(session_.frames_sent(), 1u);
  // The refinement shows the same camera: a frame, but no second latency.
  now_ += std::chrono::milliseconds(200);
  session_.on_timer(now_);
  render();
  drain();
  EXPECT_EQ(session_.frames_sent(), 2u);
  // A threshold change sends only an overlay: no frame, no latency.
  edges(2);
  render();
  drain();
  EXPECT_EQ(session_.frames_sent(), 2u);
  camera(2);
  render();
  now_ += std::chrono::milliseconds(700);
  drain();
  const std::string text = metrics_.text();
  EXPECT_NE(text.find("vicinity_motion_to_photon_seconds_count 2\n"), std::string::npos) << text;
  EXPECT_NE(text.find("vicinity_motion_to_photon_seconds_sum 0.73\n"), std::string::npos) << text;
  EXPECT_NE(text.find("vicinity_motion_to_photon_seconds_bucket{le=\"0.05\"} 1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("vicinity_motion_to_photon_seconds_bucket{le=\"1\"} 2\n"), std::string::npos) << text;
  EXPECT_EQ(metrics_.frames_sent.load(), 3u);
}

TEST_F(SessionTest, ProtocolVersionMismatchClosesAfterTheError) {
  hello(64, 48, 2);
  EXPECT_TRUE(session_.close_after_flush());
  const auto out = drain();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].error().code(), v1::PROTOCOL_VERSION);
}

TEST_F(SessionTest, BadMessagesGetErrorsAndChangeNothing) {
  hello(64, 48);
  still();
  drain();
  session_.on_message("\xff\xff\xff", now_);
  v1::ClientMessage m;
  m.mutable_camera()->mutable_eye()->set_x(std::numeric_limits<double>::quiet_NaN());
  m.mutable_camera()->mutable_target();
  m.mutable_camera()->set_fov_deg(40);
  send(m);
  session_.on_message(std::string(config_.max_message_bytes + 1, 'x'), now_);
  const auto out = drain();
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].error().code(), v1::MALFORMED);
  EXPECT_EQ(out[1].error().field(), "camera.eye");
  EXPECT_EQ(out[2].error().code(), v1::TOO_LARGE);
  EXPECT_EQ(render(), Work::none);
  EXPECT_EQ(metrics_.errors_sent.load(), 3u);
}

}  // namespace
}  // namespace vicinity::session
