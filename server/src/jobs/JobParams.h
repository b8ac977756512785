// JobParams: the canonical text of a bake's parameters and of a crop, the parts of a job's
// content address (jobs/JobStore.h). Equal settings give equal text, and parsing the text gives
// settings that bake the same file.
//
// Params: space-separated key=value in this fixed order, numbers printed so they read back
// exactly (%.9g for floats, %.17g for doubles):
//   resolution=16 samples=49 seed=0 background=uniform:1 gamma=2 max_distance=none
//   adaptive=off probe=0 inside=exact light=none
// background=sky:UX,UY,UZ:TOP:BOTTOM; max_distance=R; adaptive=TOL:MIN; inside=off or
// inside=back-faces:FRACTION; light=LX,LY,LZ:INTENSITY. Only what changes a bake's output is part
// of it: neighbour culling and its reach are exact (they change speed, not textures) and are not.
//
// Crop: the canonical description of scene/SceneHash.h describe() ("all", "box lo..hi",
// "attribute NAME in [lo, hi]", joined by "; "), which is also what texture files record.
#pragma once

#include <string>

#include "bake/BakeSettings.h"
#include "scene/Crop.h"

namespace vicinity {

std::string canonical_params(const BakeSettings& settings);
// Throws InputError naming the field for unknown, missing, repeated or malformed keys and for
// settings that do not validate.
BakeSettings parse_params(const std::string& text);

// The inverse of describe(const Crop&). Throws InputError for text describe() does not produce.
Crop parse_crop(const std::string& description);

}  // namespace vicinity
