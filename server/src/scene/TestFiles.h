// Helpers for the scene tests: throw-away files and assertions on InputError messages.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <string>
#include <string_view>

#include "base/InputError.h"

namespace vicinity::testing {

// A fresh path in a per-process temp directory; the file holds `content` (binary-safe).
inline std::string write_temp_file(std::string_view name, std::string_view content) {
  static std::atomic<int> counter{0};
  const auto dir = std::filesystem::temp_directory_path() / ("vicinity-scene-tests-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / (std::to_string(counter++) + "-" + std::string(name));
  std::ofstream(path, std::ios::binary).write(content.data(), static_cast<std::streamsize>(content.size()));
  return path.string();
}

inline std::string temp_path(std::string_view name) { return write_temp_file(name, ""); }

// Runs f, expects an InputError whose message contains every one of `parts`; returns the message.
inline std::string expect_input_error(const std::function<void()>& f, std::initializer_list<std::string_view> parts) {
  try {
    f();
  } catch (const InputError& e) {
    const std::string message = e.what();
    for (std::string_view part : parts)
      EXPECT_NE(message.find(part), std::string::npos) << "message '" << message << "' lacks '" << part << "'";
    return message;
  }
  ADD_FAILURE() << "expected an InputError";
  return {};
}

}  // namespace vicinity::testing
