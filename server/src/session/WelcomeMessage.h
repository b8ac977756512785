// WelcomeMessage: the server's answer to a valid Hello: protocol version, the scene summary
// (count, bounds, attributes with their finite ranges as `vicinity info` reports them), the
// baked textures and their crop, the limits, a default camera framing the session's initial crop
// (or the whole scene: --frame scene), with the configured up axis, and a series' steps.
#pragma once

#include <optional>

#include "session/MessageValidation.h"
#include "catalog/SceneCatalog.h"
#include "session/SessionConfig.h"
#include "vicinity.pb.h"

namespace vicinity::session {

// `textures`: what the session shades with (null: none); `series`: the series `scene` is a step
// of (null: a single scene), listed in Welcome.series.
v1::ServerMessage welcome_message(const CatalogScene& scene, const SceneTextures* textures, const SessionConfig& config,
                                  const Viewport& viewport, const StepCache* series = nullptr);

// The parts other messages share: a scene's bounds and attributes (Welcome, StepShown), a
// TextureSummary (Welcome, StepShown, the textures message), a step's summary and a series'
// step list (Welcome.series, SeriesSteps).
void set_scene_summary(const CatalogScene& scene, v1::Box& bounds,
                       google::protobuf::RepeatedPtrField<v1::AttributeSummary>& attributes);
void set_texture_summary(const SceneTextures* textures, v1::TextureSummary& out);
void set_step_summary(std::size_t index, const StepInfo& info, v1::StepSummary& out);
void set_series_steps(const StepCache& series, google::protobuf::RepeatedPtrField<v1::StepSummary>& steps);

// serve --follow: refreshes `series` (StepCache::refresh) and returns the SeriesSteps message for
// every session when its steps changed (appended, or listed again with the reason).
std::optional<v1::ServerMessage> follow_series(StepCache& series);

}  // namespace vicinity::session
