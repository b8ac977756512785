// A session on a series (SessionSteps.cpp), driven as the Server drives it: SelectStep waits for
// the step cache's loader, shows the step with the camera kept, renders it, and refuses what it
// cannot show.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "base/TestFiles.h"
#include "catalog/StepCache.h"
#include "scene/Generators.h"
#include "scene/SeriesGenerator.h"
#include "session/Session.h"

namespace vicinity::session {
namespace {

Scene cylinder() {
  GeneratorParams p;
  p.count = 1500;
  return generate(GeneratorKind::Cylinder, p);
}

class SessionStepsTest : public ::testing::Test {
 protected:
  SessionStepsTest() : dir_("session-steps"), catalog_(device_, {}) {
    const std::string path = (dir_.path() / "run.lammpstrj").string();
    write_series(cylinder(), 4, path);
    SeriesOptions options;
    options.keep_index = false;
    steps_ = std::make_shared<StepCache>("run", std::make_shared<SceneSeries>(path, options), Crop{}, LoadOptions{}, device_,
                                         StepCacheConfig{});
    catalog_.add_series(steps_);
    session_ = std::make_unique<Session>(1, SessionContext{catalog_, nullptr, config_, metrics_}, steps_->get(0), [] {});
  }

  void send(const v1::ClientMessage& m) { session_->on_message(m.SerializeAsString(), Clock::now()); }
  void start(bool still = true) {
    v1::ClientMessage m;
    m.mutable_hello()->set_protocol_version(kProtocolVersion);
    m.mutable_hello()->set_viewport_width(48);
    m.mutable_hello()->set_viewport_height(32);
    send(m);
    v1::ClientMessage q;
    q.mutable_quality()->set_quality(still ? v1::STILL : v1::INTERACTIVE);
    send(q);
    v1::ClientMessage c;
    c.mutable_camera()->set_seq(1);
    c.mutable_camera()->mutable_eye()->set_y(-3);
    c.mutable_camera()->mutable_eye()->set_z(0.5);
    c.mutable_camera()->mutable_target()->set_z(0.5);
    c.mutable_camera()->set_fov_deg(40);
    send(c);
  }
  void select(std::uint32_t k) {
    v1::ClientMessage m;
    m.mutable_select_step()->set_index(k);
    send(m);
  }
  // What the session sends once the loaders are done (on_step_ready as the Server's wake-ups call it).
  std::vector<v1::ServerMessage> settle(Clock::time_point now = Clock::now()) {
    for (int i = 0; i < 300 && session_->has_output() == false; ++i) {
      session_->on_step_ready(Clock::now());
      if (session_->has_output()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (const auto job = session_->take_job(std::max(now, Clock::now()))) session_->run(*job);
    std::vector<v1::ServerMessage> out;
    std::string message;
    while (const auto w = session_->next_write()) {
      message.append(w->data);
      session_->wrote(*w);
      if (w->last) {
        out.emplace_back().ParseFromString(message);
        message.clear();
      }
    }
    return out;
  }
  static const v1::ServerMessage* first_of(const std::vector<v1::ServerMessage>& out, v1::ServerMessage::KindCase kind) {
    for (const auto& m : out)
      if (m.kind_case() == kind) return &m;
    return nullptr;
  }

  testing::TempDir dir_;
  EmbreeDevice device_;
  SceneCatalog catalog_;
  std::shared_ptr<StepCache> steps_;
  SessionConfig config_;
  Metrics metrics_;
  std::unique_ptr<Session> session_;
};

TEST_F(SessionStepsTest, WelcomeListsTheStepsAndASelectedStepIsShownWithTheCameraKept) {
  start();
  const auto first = settle();
  const v1::ServerMessage* welcome = first_of(first, v1::ServerMessage::kWelcome);
  ASSERT_TRUE(welcome);
  ASSERT_EQ(welcome->welcome().series().steps_size(), 4);
  EXPECT_EQ(welcome->welcome().series().steps(3).timestep(), 300);
  const v1::ServerMessage* frame0 = first_of(first, v1::ServerMessage::kFrame);
  ASSERT_TRUE(frame0);
  EXPECT_EQ(frame0->frame().step(), 0u);

  select(2);
  const auto out = settle();
  const v1::ServerMessage* shown = first_of(out, v1::ServerMessage::kStepShown);
  ASSERT_TRUE(shown);
  EXPECT_EQ(shown->step_shown().step().index(), 2u);
  EXPECT_EQ(shown->step_shown().scene_id(), "run@2");
  EXPECT_EQ(shown->step_shown().step().count(), steps_->get(2)->scene.size());
  const v1::ServerMessage* frame2 = first_of(out, v1::ServerMessage::kFrame);
  ASSERT_TRUE(frame2) << "no new Camera is needed: the view carries over";
  EXPECT_EQ(frame2->frame().step(), 2u);
  EXPECT_EQ(frame2->frame().camera_seq(), 1u);
  EXPECT_NE(frame2->frame().payload(), frame0->frame().payload()) << "the particles moved";
}

TEST_F(SessionStepsTest, ANewerSelectionReplacesOneStillLoading) {
  start();
  settle();
  select(1);
  select(3);
  const auto out = settle();
  int shown = 0;
  for (const auto& m : out)
    if (m.kind_case() == v1::ServerMessage::kStepShown) {
      ++shown;
      EXPECT_EQ(m.step_shown().step().index(), 3u);
    }
  EXPECT_EQ(shown, 1);
}

TEST_F(SessionStepsTest, StepsInQuickSuccessionAreDraftsRefinedOnceTheyRest) {
  config_.refine_delay_ms = 5000;  // every step below comes well within it
  start(false);
  settle();
  select(1);
  select(2);  // a play: the second step within the refine delay of the first
  const auto out = settle();
  const v1::ServerMessage* frame = first_of(out, v1::ServerMessage::kFrame);
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->frame().step(), 2u);
  EXPECT_FALSE(frame->frame().final());
  EXPECT_EQ(frame->frame().reduce(), 2u);
  // Once the steps rest for the refine delay, the same step is refined to a final frame.
  const Clock::time_point later = Clock::now() + std::chrono::seconds(6);
  session_->on_timer(later);
  const auto refined = settle(later);
  const v1::ServerMessage* final_frame = first_of(refined, v1::ServerMessage::kFrame);
  ASSERT_TRUE(final_frame);
  EXPECT_EQ(final_frame->frame().step(), 2u);
  EXPECT_TRUE(final_frame->frame().final());
  EXPECT_EQ(final_frame->frame().reduce(), 1u);
}

TEST_F(SessionStepsTest, AnIndexPastTheEndIsRefusedAndASingleSceneHasNoSteps) {
  start();
  settle();
  select(4);
  const auto out = settle();
  const v1::ServerMessage* error = first_of(out, v1::ServerMessage::kError);
  ASSERT_TRUE(error);
  EXPECT_EQ(error->error().code(), v1::INVALID_VALUE);
  EXPECT_EQ(error->error().field(), "select_step.index");
  EXPECT_NE(error->error().message().find("the series has 4 steps (0..3)"), std::string::npos) << error->error().message();

  auto single = catalog_.make("ball.ply", cylinder(), Crop{});
  catalog_.add(single);
  Session plain(2, SessionContext{catalog_, nullptr, config_, metrics_}, single, [] {});
  v1::ClientMessage hello;
  hello.mutable_hello()->set_protocol_version(kProtocolVersion);
  hello.mutable_hello()->set_viewport_width(8);
  hello.mutable_hello()->set_viewport_height(8);
  plain.on_message(hello.SerializeAsString(), Clock::now());
  v1::ClientMessage m;
  m.mutable_select_step()->set_index(0);
  plain.on_message(m.SerializeAsString(), Clock::now());
  std::vector<std::string> kinds;
  while (const auto w = plain.next_write()) {
    v1::ServerMessage parsed;
    parsed.ParseFromString(std::string(w->data));
    if (parsed.has_welcome()) {
      EXPECT_FALSE(parsed.welcome().has_series());
    }
    if (parsed.has_error()) kinds.push_back(parsed.error().field() + ": " + parsed.error().message());
    plain.wrote(*w);
  }
  ASSERT_EQ(kinds.size(), 1u);
  EXPECT_TRUE(kinds[0].starts_with("select_step.index: ")) << kinds[0];
  EXPECT_NE(kinds[0].find("scene 'ball' is not a series of timesteps"), std::string::npos) << kinds[0];
}

}  // namespace
}  // namespace vicinity::session
