// Internals of the ray caster shared by its source files, its tests and benchmarks (not a public
// API).
#pragma once

#include "engine/render/raycaster.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>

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

// Sub-pixel offsets of the supersampling patterns, in [0, 1)^2 (the hot loop's, and the GPU
// renderer's in src/viewer). 4 samples: the rotated grid (RGSS); otherwise a rank-1 lattice
// (k + 1/2) / n, frac(k m / n + 1/(2n)) with m coprime to n near n / golden ratio: every row and
// column of the n x n grid holds exactly one sample, like the rotated grid, and the pattern is not
// aligned with the axes. n is clamped to [1, kMaxSupersamples]; returns it.
inline constexpr int kMaxSupersamples = 64;
inline int supersampleOffsets(int n, float ox[], float oy[]) {
  n = std::clamp(n, 1, kMaxSupersamples);
  if (n == 1) {
    ox[0] = oy[0] = 0.5f;
    return 1;
  }
  if (n == 4) {
    const float rx[4] = {0.375f, 0.875f, 0.125f, 0.625f}, ry[4] = {0.125f, 0.375f, 0.625f, 0.875f};
    for (int k = 0; k < 4; ++k) ox[k] = rx[k], oy[k] = ry[k];
    return 4;
  }
  const double target = n / 1.6180339887498949;
  int m = 1;
  for (int c = 1; c < n; ++c)
    if (std::gcd(c, n) == 1 && std::abs(c - target) < std::abs(m - target)) m = c;
  for (int k = 0; k < n; ++k) {
    ox[k] = float((k + 0.5) / n);
    oy[k] = float(((std::int64_t(k) * m) % n + 0.5) / n);
  }
  return n;
}

// ---- What the hot loop reads: one description for flat and streamed maps ------------------

inline constexpr int kMaxLevels = 32;

// A level's texels as the hot loop addresses them: texel (i, j) lies in tile
// (i >> shift, j >> shift), whose texel offset from `base` is pages[ty * tilesX + tx] (-1: not
// resident), at (j & mask) * stride + (i & mask) within it (mask = 2^shift - 1). A flat level is
// one tile of 2^30 texels at offset 0 with stride = its width: it pays the same few operations.
struct LevelTexels {
  Layout layout;
  const float* base = nullptr;  // RGBA float
  const std::int32_t* pages = nullptr;
  int shift = 30, tilesX = 1, tilesY = 1, stride = 0;
  std::uint32_t firstTile = 0;  // key of the level's tile 0 (TileUse)
};

struct MapTexels {
  int count = 0;
  std::array<LevelTexels, kMaxLevels> level;
  TileUse* use = nullptr;  // receives the tiles touched and missed (null: not recorded)
};

// The hot loop (raycaster.cpp): `level` is the level every ray asks for; where its tiles are not
// resident a ray samples the finest coarser level that is, the same ray mapped through that
// level's layout (a map's coarsest level must be resident whole).
void renderTexels(const MapTexels& map, const Camera& camera, const RenderOptions& options,
                  int level, Frame& out, bool simd);

// mipLevelFor for a map whose finest level has texels of `delta` and which has `levels` levels.
int mipLevel(double delta, int levels, const Camera& camera, const RenderOptions& options,
             int width, int height);

}  // namespace occ::detail
