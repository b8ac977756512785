// MessageValidation: turns a client's protobuf messages into the renderer's plain settings,
// refusing anything out of range with an InputError whose location names the field
// ("camera.fov_deg", "crop.box", "shading.colormap", ...), so the Error the session sends says
// exactly what to fix. Pure functions of the message, the scene and the limits; no state.
#pragma once

#include <cstdint>
#include <string>

#include "session/SessionConfig.h"
#include "render/Camera.h"
#include "render/RenderSettings.h"
#include "scene/Crop.h"
#include "scene/Scene.h"
#include "vicinity.pb.h"

namespace vicinity::session {

inline constexpr std::uint32_t kProtocolVersion = 1;

// An InputError naming `field` of the client's message.
[[noreturn]] void field_error(const std::string& field, const std::string& message);

struct Viewport {
  int width = 0, height = 0;
};

struct HelloChoice {
  Viewport viewport;
  v1::Codec codec = v1::ZSTD_RGB;
  int jpeg_quality = 85;
};

// The version is checked by the caller (it closes the session); this checks the rest.
HelloChoice validate_hello(const v1::Hello& hello, const SessionConfig& limits);
Viewport validate_viewport(std::uint32_t width, std::uint32_t height, const SessionConfig& limits, const std::string& field);
// Also builds a vicinity::Camera for a 16x16 image, so degenerate views (eye == target, up
// parallel to the view) are refused here rather than by a render worker.
CameraParams validate_camera(const v1::Camera& camera);
// Checks the box and attribute range against the scene (select() would throw the same later,
// but without the field name).
Crop validate_crop(const v1::Crop& crop, const Scene& scene);
EdgeSettings validate_edges(const v1::Edges& edges);

struct ShadingChoice {
  ShadingSettings shading;  // textures left null: the session attaches them when they match
  bool ao = false;
};
ShadingChoice validate_shading(const v1::Shading& shading, const Scene& scene);

}  // namespace vicinity::session
