// SessionConfig: what `vicinity serve` sets about every viewer session, with the documented
// defaults (docs/SERVER.md): message and viewport limits, the refinement delay, the frame
// deadline, the encoders' levels, live AO and the default camera. Plain data, filled by
// app/ServeCommand.cpp as part of net::ServerConfig.
#pragma once

#include <cstdint>

#include "live/LiveBakeService.h"
#include "math/Vec3.h"

namespace vicinity::session {

struct SessionConfig {
  std::uint32_t max_message_bytes = 64 * 1024;
  std::uint32_t max_viewport_width = 3840, max_viewport_height = 2160;
  double refine_delay_ms = 150;      // INTERACTIVE: camera rest before the lossless refinement
  double frame_deadline_ms = 10000;  // a frame still rendering after this fails (RENDER_FAILED); 0: none
  int zstd_level = 1;
  int default_jpeg_quality = 85;
  LiveAoConfig live;                 // vicinity shading that follows the crop (docs/LIVE_AO.md)
  Vec3d up_axis{0, 0, 1};            // the default camera's up (--up-axis)
  bool frame_whole_scene = false;    // --frame scene: the default camera frames the scene, not the session's crop
};

}  // namespace vicinity::session
