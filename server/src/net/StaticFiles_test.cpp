#include "net/StaticFiles.h"

#include <gtest/gtest.h>

#include <fstream>
#include <unistd.h>

namespace vicinity::net {
namespace {

namespace fs = std::filesystem;

class StaticFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = fs::temp_directory_path() / ("vicinity_static_" + std::to_string(::getpid()));
    fs::remove_all(base_);
    fs::create_directories(base_ / "web" / "assets");
    write(base_ / "web" / "index.html", "<html>");
    write(base_ / "web" / "assets" / "app.js", "js");
    write(base_ / "web" / "assets" / "app.js.gz", "gz");
    write(base_ / "web" / "style.css", "css");
    write(base_ / "secret.txt", "secret");
    fs::create_symlink(base_ / "secret.txt", base_ / "web" / "link.txt");
    root_ = fs::canonical(base_ / "web");
  }
  void TearDown() override { fs::remove_all(base_); }
  static void write(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

  fs::path base_, root_;
};

TEST_F(StaticFilesTest, IndexForRootAndDirectories) {
  const StaticFile f = resolve_static(root_, "/", false);
  EXPECT_EQ(f.status, 200);
  EXPECT_EQ(f.path, root_ / "index.html");
  EXPECT_EQ(f.mime, "text/html; charset=utf-8");
}

TEST_F(StaticFilesTest, MimeTypes) {
  EXPECT_EQ(resolve_static(root_, "/style.css", false).mime, "text/css; charset=utf-8");
  EXPECT_EQ(mime_type("a.mjs"), "text/javascript; charset=utf-8");
  EXPECT_EQ(mime_type("a.wasm"), "application/wasm");
  EXPECT_EQ(mime_type("a.json"), "application/json");
  EXPECT_EQ(mime_type("a.map"), "application/json");
  EXPECT_EQ(mime_type("a.png"), "image/png");
  EXPECT_EQ(mime_type("a.svg"), "image/svg+xml");
  EXPECT_EQ(mime_type("a.bin"), "application/octet-stream");
}

TEST_F(StaticFilesTest, GzipSiblingOnlyWhenAccepted) {
  const StaticFile plain = resolve_static(root_, "/assets/app.js", false);
  EXPECT_FALSE(plain.gzip);
  EXPECT_EQ(plain.path, root_ / "assets" / "app.js");
  const StaticFile gz = resolve_static(root_, "/assets/app.js", true);
  EXPECT_TRUE(gz.gzip);
  EXPECT_EQ(gz.path, root_ / "assets" / "app.js.gz");
  EXPECT_EQ(gz.mime, "text/javascript; charset=utf-8");
  EXPECT_FALSE(resolve_static(root_, "/style.css", true).gzip);  // no sibling
}

TEST_F(StaticFilesTest, TraversalRefused) {
  for (const char* p : {"/../secret.txt", "/assets/../../secret.txt", "/./index.html", "/%2e%2e/secret.txt",
                        "/..%2fsecret.txt", "/assets\\..\\index.html", "//etc/passwd", "relative"})
    EXPECT_EQ(resolve_static(root_, p, false).status, 403) << p;
}

TEST_F(StaticFilesTest, SymlinkOutOfRootRefused) { EXPECT_EQ(resolve_static(root_, "/link.txt", false).status, 403); }

TEST_F(StaticFilesTest, MissingIs404) {
  EXPECT_EQ(resolve_static(root_, "/nope.js", false).status, 404);
  EXPECT_EQ(resolve_static(root_, "/assets/", false).status, 404);  // no index.html there
}

}  // namespace
}  // namespace vicinity::net
