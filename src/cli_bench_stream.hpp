// occ bench's warm-frame comparison: one map drawn whole in memory (RenderMap, "flat") and
// streamed through a tile cache (every tile of the view resident: a warm frame) by the same hot
// loop, frames of the two alternating in one process, medians side by side.
#pragma once

#include "engine/maps/env_map.hpp"

#include <string>

namespace occ::cli {

// Prints one line per mode (point, bilinear, bicubic, bilinear + dup) at w x h for `map`
// (labelled `label`), and returns the worst streamed / flat ratio of the medians.
double benchStreamedVsFlat(EnvMap map, const std::string& label, int w, int h, int threads,
                           int frames);

}  // namespace occ::cli
