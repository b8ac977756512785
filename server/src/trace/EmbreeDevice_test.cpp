#include "trace/EmbreeDevice.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <thread>

namespace vicinity {
namespace {

// An Embree call that fails: a geometry type that does not exist (Embree 3.13 reports it as
// RTC_ERROR_UNKNOWN, "invalid geometry type").
void provoke_error(EmbreeDevice& device) {
  RTCGeometry g = rtcNewGeometry(device.handle(), static_cast<RTCGeometryType>(9999));
  if (g) rtcReleaseGeometry(g);
}

TEST(EmbreeDevice, AnErrorIsThrownByItsOwnThreadsCheckOnly) {
  EmbreeDevice device;
  provoke_error(device);
  // Another thread's check sees nothing of it (it used to take the one shared slot).
  bool other_threw = false;
  std::thread other([&] {
    try {
      device.check("other thread");
    } catch (const std::runtime_error&) {
      other_threw = true;
    }
  });
  other.join();
  EXPECT_FALSE(other_threw);
  try {
    device.check("making a geometry");
    FAIL() << "the failing thread's check did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("making a geometry: Embree error 1: invalid geometry type"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(device.check("again"));  // reported once
}

TEST(EmbreeDevice, ErrorsOfTwoThreadsStaySeparate) {
  EmbreeDevice device;
  std::string messages[2];
  std::thread threads[2];
  for (int t = 0; t < 2; ++t)
    threads[t] = std::thread([&, t] {
      for (int round = 0; round < 200; ++round) {
        if (t == 0) provoke_error(device);
        try {
          device.check(t == 0 ? "failing" : "clean");
        } catch (const std::runtime_error& e) {
          if (messages[t].empty()) messages[t] = e.what();
        }
      }
    });
  for (std::thread& t : threads) t.join();
  EXPECT_NE(messages[0].find("failing: Embree error"), std::string::npos) << messages[0];
  EXPECT_TRUE(messages[1].empty()) << messages[1];
}

}  // namespace
}  // namespace vicinity
