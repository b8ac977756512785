// Helpers for the scene tests: throw-away files, assertions on InputError messages, a selection's indices.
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
#include <vector>

#include "base/InputError.h"
#include "scene/Crop.h"
#include "scene/Loader.h"

namespace vicinity::testing {

// The per-process directory the helpers below write into, removed when the tests exit.
inline const std::filesystem::path& temp_dir() {
  struct Dir {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("vicinity-scene-tests-" + std::to_string(::getpid()));
    Dir() { std::filesystem::create_directories(path); }
    ~Dir() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Dir dir;
  return dir.path;
}

// A fresh path in temp_dir() whose file holds `content` (binary-safe).
inline std::string write_temp_file(std::string_view name, std::string_view content) {
  static std::atomic<int> counter{0};
  const auto path = temp_dir() / (std::to_string(counter++) + "-" + std::string(name));
  std::ofstream(path, std::ios::binary).write(content.data(), static_cast<std::streamsize>(content.size()));
  return path.string();
}

// A file with its own name in its own directory, removed with the object: for tests whose
// messages must show a predictable path.
class TempFile {
 public:
  TempFile(const std::string& filename, const std::string& content) {
    static std::atomic<int> counter{0};
    dir_ = temp_dir() / ("file-" + std::to_string(counter++));
    std::filesystem::create_directories(dir_);
    path_ = (dir_ / filename).string();
    std::ofstream(path_, std::ios::binary) << content;
  }
  ~TempFile() {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::filesystem::path dir_;
  std::string path_;
};

// A particle's absolute position within `tolerance` on every axis (the loader tests' check).
inline void expect_position(const Scene& scene, std::size_t i, double x, double y, double z, double tolerance) {
  const Vec3d p = scene.position(i);
  EXPECT_NEAR(p.x, x, tolerance) << "particle " << i;
  EXPECT_NEAR(p.y, y, tolerance) << "particle " << i;
  EXPECT_NEAR(p.z, z, tolerance) << "particle " << i;
}

inline std::string testdata(const std::string& name) { return std::string(VICINITY_TESTDATA_DIR) + "/" + name; }

// what() of the InputError that loading `path` must throw.
inline std::string load_error(const std::string& path, const LoadOptions& options = {}) {
  try {
    (void)load_scene(path, options);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << path << " loaded without an InputError";
  return {};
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

// The scene indices a selection holds, in order.
inline std::vector<std::uint32_t> ids(const CropSelection& s) {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < s.size(); ++i) out.push_back(s[i]);
  return out;
}

}  // namespace vicinity::testing
