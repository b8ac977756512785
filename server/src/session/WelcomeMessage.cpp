#include "session/WelcomeMessage.h"

#include "catalog/StepCache.h"
#include "jobs/JobParams.h"
#include "render/CategoricalColors.h"

namespace vicinity::session {

namespace {
void set(v1::Vec3* out, const Vec3d& v) {
  out->set_x(v.x);
  out->set_y(v.y);
  out->set_z(v.z);
}
}  // namespace

void set_scene_summary(const CatalogScene& scene, v1::Box& bounds,
                       google::protobuf::RepeatedPtrField<v1::AttributeSummary>& attributes) {
  set(bounds.mutable_min(), scene.scene.bounds().lo);
  set(bounds.mutable_max(), scene.scene.bounds().hi);
  for (const auto& [name, stats] : scene.stats.attributes) {
    v1::AttributeSummary* a = attributes.Add();
    a->set_name(name);
    a->set_min(stats.min);
    a->set_max(stats.max);
    if (const Attribute* attribute = scene.scene.find_attribute(name); attribute && attribute->categorical()) {
      for (const std::string& label : attribute->labels) a->add_labels(label);
      for (const Vec3f& c : categorical_colors_srgb(*attribute)) a->add_label_colors(packed_rgb(c));
    }
  }
}

void set_texture_summary(const SceneTextures* textures, v1::TextureSummary& t) {
  t.set_available(textures != nullptr);
  if (!textures) return;
  t.set_crop(textures->crop_key());
  t.set_resolution(static_cast<std::uint32_t>(textures->resolution()));
  t.set_bake_id(textures->bake_id());
}

void set_step_summary(std::size_t index, const StepInfo& info, v1::StepSummary& out) {
  out.set_index(static_cast<std::uint32_t>(index));
  out.set_timestep(info.timestep.value_or(static_cast<std::int64_t>(index)));
  out.set_count(info.count.value_or(0));
  out.set_has_time(info.time.has_value());
  out.set_time(info.time.value_or(0.0));
}

void set_series_steps(const StepCache& series, google::protobuf::RepeatedPtrField<v1::StepSummary>& steps) {
  const std::vector<StepInfo> infos = series.series().steps();
  steps.Reserve(static_cast<int>(infos.size()));
  for (std::size_t k = 0; k < infos.size(); ++k) set_step_summary(k, infos[k], *steps.Add());
}

std::optional<v1::ServerMessage> follow_series(StepCache& series) {
  const RefreshResult r = series.refresh();
  if (r.added == 0 && !r.reindexed) return std::nullopt;
  v1::ServerMessage m;
  v1::SeriesSteps* steps = m.mutable_series_steps();
  steps->set_series_id(series.id());
  set_series_steps(series, *steps->mutable_steps());
  steps->set_message(r.error);
  return m;
}

v1::ServerMessage welcome_message(const CatalogScene& scene, const SceneTextures* textures, const SessionConfig& config,
                                  const Viewport& viewport, const StepCache* series) {
  v1::ServerMessage m;
  v1::Welcome* w = m.mutable_welcome();
  w->set_protocol_version(kProtocolVersion);
  w->set_server("vicinity serve");
  w->set_count(scene.scene.size());
  w->set_scene_id(scene.id);
  w->set_scene_source(scene.source.string());
  w->set_radius_warning(radius_warning(scene.stats.overlaps));
  set_scene_summary(scene, *w->mutable_bounds(), *w->mutable_attributes());
  set_texture_summary(textures, *w->mutable_textures());
  if (series && scene.step) {
    v1::SeriesSummary* s = w->mutable_series();
    set_series_steps(*series, *s->mutable_steps());
    s->set_step(static_cast<std::uint32_t>(scene.step->index));
    s->set_follow(series->config().follow);
    s->set_step_cache_bytes(series->config().memory_limit);
    s->set_series_id(series->id());
  }
  v1::Limits* l = w->mutable_limits();
  l->set_max_viewport_width(config.max_viewport_width);
  l->set_max_viewport_height(config.max_viewport_height);
  l->set_max_message_bytes(config.max_message_bytes);
  l->set_refine_delay_ms(config.refine_delay_ms);
  v1::LiveAoSummary* live = w->mutable_live_ao();
  live->set_enabled(config.live.enabled);
  if (config.live.enabled) {
    const BakeSettings& s = config.live.settings;
    live->set_params(canonical_params(s));
    live->set_memory_limit(config.live.memory_limit);
    live->set_resolution(static_cast<std::uint32_t>(s.resolution));
    live->set_samples(static_cast<std::uint32_t>(s.samples));
    live->set_seed(s.seed);
    live->set_hidden_probe(static_cast<std::uint32_t>(s.hidden_probe));
    live->set_max_distance(s.max_distance ? *s.max_distance : 0.0);
  }
  const CameraParams c = CameraParams::framing(config.frame_whole_scene ? scene.scene.bounds() : scene.initial_bounds,
                                               static_cast<double>(viewport.width) / viewport.height, 40.0, config.up_axis);
  v1::Camera* cam = w->mutable_default_camera();
  set(cam->mutable_eye(), c.eye);
  set(cam->mutable_target(), c.look_at);
  set(cam->mutable_up(), c.up);
  cam->set_fov_deg(c.fov_deg);
  return m;
}

}  // namespace vicinity::session
