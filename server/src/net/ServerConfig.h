// ServerConfig: everything `vicinity serve` can set about the server, with the documented
// defaults (docs/SERVER.md). Plain data, filled by app/ServeCommand.cpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "live/LiveBakeService.h"
#include "math/Vec3.h"

namespace vicinity::net {

struct ServerConfig {
  std::string host = "127.0.0.1";  // any other address needs a token
  int port = 8080;                 // 0: the system picks a free one (printed on start)
  std::filesystem::path web_dir;   // static client; must exist
  std::filesystem::path data_dir;  // reserved for the REST issue (bake outputs); empty: none
  std::string token;               // empty: no token (only allowed on loopback)
  int threads = 0;                 // render worker threads; 0: all cores
  std::uint32_t max_message_bytes = 64 * 1024;
  std::uint32_t max_viewport_width = 3840, max_viewport_height = 2160;
  int max_sessions = 16;
  double refine_delay_ms = 150;    // INTERACTIVE: camera rest before the lossless refinement
  double frame_deadline_ms = 10000;  // a frame still rendering after this fails (RENDER_FAILED); 0: none
  int zstd_level = 1;
  int default_jpeg_quality = 85;
  LiveAoConfig live;               // vicinity shading that follows the crop (docs/LIVE_AO.md)
  Vec3d up_axis{0, 0, 1};           // the default camera's up (--up-axis)
  bool frame_whole_scene = false;   // --frame scene: the default camera frames the scene, not the session's crop
};

// Loopback addresses, where no token is required: 127.0.0.0/8, ::1 and "localhost".
bool is_loopback(const std::string& host);

}  // namespace vicinity::net
