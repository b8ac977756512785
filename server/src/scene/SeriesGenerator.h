// The deterministic series generator behind `vicinity gen KIND --steps N`: step 0 is the KIND
// scene (scene/Generators.h) and each later step moves every particle by a simple flow, a swirl
// about the vertical axis through the scene's centre that turns faster near the axis and at the
// top (so neighbourhoods shear, as in an MPM run where most particles move), with a slow
// vertical sway. Step s is a closed form of step 0 (no integration, no error that builds up), so
// any step is made alone and the same on every machine.
//
// write_series() writes the steps as one multi-step LAMMPS dump (with ids) or, when the output
// name holds '*' or a printf-style "%d" / "%05d", as numbered files (.lammpstrj, .ply or .csv),
// the number being the step's timestep value (100 per step).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scene/Scene.h"

namespace vicinity {

inline constexpr std::int64_t kGeneratedTimestepStride = 100;

// Step `step` of the flow that starts at `base`.
Scene flow_step(const Scene& base, std::uint64_t step);

// The file names a numbered output pattern gives for `steps` steps; a name without '*' or '%d'
// gives an empty list (one multi-step file).
std::vector<std::string> numbered_names(const std::string& pattern, std::uint64_t steps);

// Writes steps 0..steps-1 of the flow from `base`; returns the files written.
std::vector<std::string> write_series(const Scene& base, std::uint64_t steps, const std::string& output);

// Appends one LAMMPS dump block (ITEM: TIMESTEP ... ITEM: ATOMS id x y z radius ATTRIBUTES) of
// `scene` to `out`; ids are 1-based row numbers, positions absolute, shortest round-trip float32 text.
void append_dump_block(const Scene& scene, std::int64_t timestep, std::string& out);

}  // namespace vicinity
