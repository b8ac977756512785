// WelcomeMessage: the server's answer to a valid Hello: protocol version, the scene summary
// (count, bounds, attributes with their finite ranges as `vicinity info` reports them), the
// baked textures and their crop, the limits, and a default camera framing the session's initial crop
// (or the whole scene: --frame scene), with the configured up axis.
#pragma once

#include "session/MessageValidation.h"
#include "catalog/SceneCatalog.h"
#include "session/SessionConfig.h"
#include "vicinity.pb.h"

namespace vicinity::session {

// `textures`: what the session shades with (null: none).
v1::ServerMessage welcome_message(const CatalogScene& scene, const SceneTextures* textures, const SessionConfig& config,
                                  const Viewport& viewport);

}  // namespace vicinity::session
