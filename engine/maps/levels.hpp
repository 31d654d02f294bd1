// The mip levels of a map, shared by the ray caster's in-memory maps and the tiled map files so
// that both hold the same texels: level 0 is the map with guard kRenderGuard; level k + 1 is the
// same layout at twice level k's delta (its own full guard band, so taps near a part's edge never
// mix parts at any level), each texel the mean of four bilinear taps of level k at the directions
// of its four quarter-texel centres (a 2 x 2 box filter that works for every layout without
// knowing its packing). Levels stop once a level's texels are coarser than kCoarsestLevelDelta.
#pragma once

#include "engine/maps/env_map.hpp"

#include <vector>

namespace occ {

// A level whose delta is above this is not made (a part is then about 30 texels wide): no view
// of a few pixels needs less.
inline constexpr double kCoarsestLevelDelta = 0.2;

// The layouts of every level of a map whose finest level is `base` (base first; every level
// with base's kind and guard).
std::vector<Layout> levelLayouts(const Layout& base);

// The next coarser level of `finer` (any layout, guard >= 1): layout
// Layout::fromDelta(kind, 2 * delta, finer.layout.guard()). Parallel; meta is copied.
EnvMap nextLevel(const EnvMap& finer);

}  // namespace occ
