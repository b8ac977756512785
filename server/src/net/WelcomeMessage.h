// WelcomeMessage: the server's answer to a valid Hello: protocol version, the scene summary
// (count, bounds, attributes with their finite ranges as `vicinity info` reports them), the
// baked textures and their crop, the limits, and a default camera framing the whole scene.
#pragma once

#include "net/MessageValidation.h"
#include "net/ServedScene.h"
#include "net/ServerConfig.h"
#include "vicinity.pb.h"

namespace vicinity::net {

v1::ServerMessage welcome_message(const ServedScene& scene, const ServerConfig& config, const Viewport& viewport);

}  // namespace vicinity::net
