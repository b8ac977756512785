// The crop options of the commands that trace (render, bake): --crop-box and --crop-attribute.
#pragma once

#include <string>
#include <vector>

#include "app/Args.h"
#include "scene/Crop.h"

namespace vicinity {

const std::vector<OptionSpec>& crop_option_specs();
Crop crop_from(const Args& args);
// `count` finite numbers separated by `delimiter`, or a UsageError naming --name.
std::vector<double> numbers_arg(const std::string& name, const std::string& text, std::size_t count, char delimiter = ',');

}  // namespace vicinity
