// The options every command that reads a particle file shares (--format, --radius, ...).
#pragma once

#include <vector>

#include "app/Args.h"
#include "scene/LoadOptions.h"

namespace vicinity {

const std::vector<OptionSpec>& load_option_specs();
LoadOptions load_options_from(const Args& args);

}  // namespace vicinity
