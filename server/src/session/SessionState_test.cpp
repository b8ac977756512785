#include "session/SessionState.h"

#include <gtest/gtest.h>

namespace vicinity::session {
namespace {

Outgoing output(const std::string& tag) {
  Outgoing o;
  o.messages.push_back(tag);
  o.is_frame = true;
  return o;
}

std::string first_message(SessionState& s) {
  const Outgoing* o = s.outgoing();
  return o && !o->messages.empty() ? o->messages.front() : std::string("(none)");
}

TEST(SessionState, NothingToStartUntilRequested) {
  SessionState s;
  EXPECT_FALSE(s.can_start());
  s.request(Work::none);
  EXPECT_FALSE(s.can_start());
  s.request(Work::frame);
  EXPECT_TRUE(s.can_start());
}

TEST(SessionState, RequestsCoalesceIntoOneRender) {
  SessionState s;
  for (int i = 0; i < 10; ++i) s.request(Work::frame);
  EXPECT_EQ(s.counters().coalesced, 9u);
  EXPECT_EQ(s.start(), Work::frame);
  EXPECT_FALSE(s.can_start());
  EXPECT_EQ(s.pending(), Work::none);
}

TEST(SessionState, LargerWorkWins) {
  SessionState s;
  s.request(Work::edges);
  s.request(Work::frame);
  s.request(Work::edges);
  EXPECT_EQ(s.start(), Work::frame);
}

TEST(SessionState, AtMostOneRenderInFlight) {
  SessionState s;
  s.request(Work::frame);
  s.start();
  s.request(Work::frame);
  EXPECT_TRUE(s.in_flight());
  EXPECT_FALSE(s.can_start());
  s.finish(std::nullopt);
  EXPECT_TRUE(s.can_start());
}

TEST(SessionState, NextRenderWaitsUntilOutputHandedToSocket) {
  SessionState s;
  s.request(Work::frame);
  s.start();
  s.finish(output("a"));
  s.request(Work::frame);
  EXPECT_FALSE(s.can_start());  // the frame still waits for the socket
  ASSERT_NE(s.outgoing(), nullptr);
  s.begin_writing();
  EXPECT_FALSE(s.can_start());  // partly written: still waiting
  s.sent();
  EXPECT_TRUE(s.can_start());
  EXPECT_EQ(s.counters().sent, 1u);
}

TEST(SessionState, NewestOutputReplacesUnsentOneAndCountsDrop) {
  SessionState s;
  s.request(Work::frame);
  s.start();
  s.finish(output("old"));
  // Past the backpressure rule (start() alone allows it): the slot itself keeps only the newest.
  s.request(Work::frame);
  s.start();
  s.finish(output("new"));
  EXPECT_EQ(s.counters().dropped, 1u);
  EXPECT_EQ(first_message(s), "new");
}

TEST(SessionState, OutputBeingWrittenIsNeverReplaced) {
  SessionState s;
  s.request(Work::frame);
  s.start();
  s.finish(output("a"));
  s.begin_writing();
  s.request(Work::frame);
  s.start();
  s.finish(output("b"));
  EXPECT_EQ(first_message(s), "a");
  EXPECT_EQ(s.counters().dropped, 1u);
}

TEST(SessionState, FloodOfRequestsAgainstSlowSocketRendersOnce) {
  SessionState s;
  s.request(Work::frame);
  s.start();
  s.finish(output("f"));
  for (int i = 0; i < 1000; ++i) {
    s.request(Work::frame);
    EXPECT_FALSE(s.can_start());
  }
  EXPECT_EQ(s.counters().started, 1u);
  EXPECT_EQ(s.counters().coalesced, 999u);
  s.begin_writing();
  s.sent();
  EXPECT_EQ(s.start(), Work::frame);
  EXPECT_EQ(s.counters().started, 2u);
}

TEST(Outgoing, FragmentsCoverEveryByteOnce) {
  Outgoing o;
  o.messages.push_back(std::string(kFragmentBytes * 2 + 5, 'a'));
  o.messages.push_back("b");
  std::size_t bytes = 0, fragments = 0, firsts = 0, lasts = 0;
  while (!o.done()) {
    const auto f = o.next();
    bytes += f.size;
    ++fragments;
    firsts += f.first;
    lasts += f.last;
    o.advance(f);
  }
  EXPECT_EQ(bytes, o.bytes());
  EXPECT_EQ(fragments, 4u);
  EXPECT_EQ(firsts, 2u);
  EXPECT_EQ(lasts, 2u);
}

}  // namespace
}  // namespace vicinity::session
