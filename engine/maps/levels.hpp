// The mip levels of a map, shared by the ray caster's in-memory maps and the tiled map files so
// that both hold the same texels: level 0 is the map with guard kRenderGuard; level k + 1 is the
// same layout at twice level k's delta (its own full guard band, so taps near a part's edge never
// mix parts at any level). Each texel of level k + 1 is the mean of four bilinear taps of level k
// at its four quarter-texel centres carried to level k through the part's own parametrisation
// (the same part, the same local coordinates: every layout's pixel coordinates are affine in its
// parts' parameters), a 2 x 2 box filter that is separable and costs a few multiply-adds a
// texel. The guard band and the redundant region hold their direction's radiance in both
// levels, so this is the radiance of the quarter-texel directions wherever the part's
// parametrisation owns them. The outer guard texels, whose taps would need texels beyond level
// k's band (two a side), take the four taps at their quarter-texel directions through
// Layout::toPixel instead. Levels stop once a level's texels are coarser than
// kCoarsestLevelDelta.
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
// Layout::fromDelta(kind, 2 * delta, finer.layout.guard()). Parallel and deterministic (the same
// texels whatever the thread count); meta is copied.
EnvMap nextLevel(const EnvMap& finer);

}  // namespace occ
