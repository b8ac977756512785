// The options every command that reads a particle file shares (--format, --radius, ...),
// --step, for the commands that read one step of a series (render, bake, info), and
// --texture-storage, for those that load textures (render, serve).
#pragma once

#include <string>
#include <vector>

#include "app/Args.h"
#include "scene/LoadOptions.h"
#include "scene/Scene.h"
#include "scene/Series.h"
#include "textures/TextureSet.h"

namespace vicinity {

const std::vector<OptionSpec>& load_option_specs();
LoadOptions load_options_from(const Args& args);

// --step K.
const OptionSpec& step_option_spec();
// The scene a command reads from SOURCE: the file as load_scene() reads it (--timestep as ever),
// or, with --step K or a SOURCE that is a pattern or a directory, one step of the series
// (scene/Series.h): K, else the step whose timestep --timestep names, else the first.
Scene load_input_scene(const std::string& source, const Args& args);
// The step --step K or --timestep T choose in `series` (default 0). Throws UsageError for both,
// InputError for a timestep no step has.
std::size_t chosen_step(const SceneSeries& series, const Args& args);
// Whether SOURCE names a numbered series (a glob pattern or a directory) rather than one file.
bool names_numbered_series(const std::string& source);
// --texture-storage full|compact|codebook (default kDefaultTextureStorage). Throws UsageError for another value.
TextureStorage texture_storage_from(const Args& args);

}  // namespace vicinity
