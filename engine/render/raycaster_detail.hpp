// Internals of the ray caster exposed for its tests and benchmarks only (not a public API).
#pragma once

#include "engine/render/raycaster.hpp"

namespace occ::detail {

// The same frame as renderFrame through the scalar (one ray at a time, no SIMD) path.
void renderFrameScalar(const RenderMap& map, const Camera& camera, const RenderOptions& options,
                       Frame& out);

// The hot loop's mapping of n directions (x, y, z; any length) to continuous pixel coordinates
// of `layout`, exactly as renderFrame runs it: SIMD or scalar, exact or fast math.
void mapDirections(const Layout& layout, bool fastMath, bool simd, const float* x, const float* y,
                   const float* z, int n, float* px, float* py);

// True when this build's hot loop uses SIMD wider than SSE (e.g. AVX2); its lane count.
int simdLanes();

}  // namespace occ::detail
