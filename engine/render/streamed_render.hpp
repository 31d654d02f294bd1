// The two ways of drawing a streamed map (engine/maps/tile_cache.hpp). Deterministic, for the
// commands (occ render, occ play): a frame waits for every tile it needs, so its pixels depend
// neither on timing nor on the budget. Streaming, for the window (and occ play --stream): a frame
// never waits; what is missing is drawn from a coarser level and requested.
#pragma once

#include "engine/render/raycaster.hpp"

#include <cstdint>
#include <functional>

namespace occ {

struct WaitedFrame {
  int passes = 0;                    // renders it took (1: everything was resident)
  std::int64_t workingSetTiles = 0;  // the tiles the final pass sampled
  std::int64_t workingSetBytes = 0;  // their texel memory in the cache
  std::int64_t tilesRead = 0;        // decoded while it waited
  double waitSeconds = 0;            // spent loading tiles
};

// Renders; while the frame missed tiles at its level, loads them (on the cache's decoders and
// this thread) and renders again. The final pass draws every ray from the view's level, so the
// frame is byte-identical for every budget that holds its working set (with what the cache's
// current frame already pins). Throws TileBudgetError, naming the budget needed, when it does not
// fit; the tile's MapError when a tile it needs cannot be read. Does not end the cache's frame:
// the caller does (TileCache::endFrame) once per displayed frame.
WaitedFrame renderFrameWaiting(const StreamedMap& map, const Camera& camera,
                               const RenderOptions& options, Frame& out, TileUse& use);

struct StreamedFrame {
  int viewLevel = 0;  // the level the view asks for (mipLevelFor)
  int level = 0;      // the level it was drawn from: coarser while the view's is mostly missing
  int missing = 0;    // tiles of the view's level it lacked (drawn coarser), requested
  bool sharp() const { return missing == 0 && level == viewLevel; }
};

// Renders once without waiting, then marks what the frame sampled as used (touch) and asks for
// what it missed (request). The frame is drawn from the view's level when the tiles its rays hit
// there (sampled on a coarse grid) are almost all resident; else from the finest coarser level
// whose are, and the view level's predicted tiles are requested (a transition's first frame of a
// map whose view-level tiles are not cached: a fast pass over its resident coarse levels, where
// drawing from the view's level would send every ray down the per-lane fallback). Once per
// displayed frame, after all its maps, the caller publishes what has loaded
// (TileCache::publish) and ends the frame (TileCache::endFrame).
StreamedFrame renderFrameStreaming(const StreamedMap& map, const Camera& camera,
                                   const RenderOptions& options, Frame& out, TileUse& use);

// Asks the cache (TileCache::request) for the tiles of the view's level that a frame of it will
// sample, predicted from its rays, before the frame is drawn: their decodes start now instead of
// after a frame that finds them missing. For a frame about to be cast on another thread (the
// viewer's at-rest cast), which would otherwise request them only when it ends.
void requestViewTiles(const StreamedMap& map, const Camera& camera, const RenderOptions& options,
                      int width, int height);

// Maps a grid of the view's pixel rays (PixelRays, camera.hpp; the camera as given: limit it
// first where it must be) to texel coordinates of `layout` as the ray caster maps them
// (detail::mapDirections, SIMD, exact or `fastMath`): the pixel centres every `step` pixels along
// each axis, and the last column and row. Calls row(px, py, n) once per grid row, top first, with
// the row's n coordinates (the same n every row). What the view's rays reach, for the callers
// that predict a view's tiles from it (requestViewTiles here, the GPU path's atlas).
using PixelGridRow = std::function<void(const float* px, const float* py, int n)>;
void mapPixelGrid(const Layout& layout, const Camera& camera, int width, int height, int step,
                  bool fastMath, const PixelGridRow& row);

}  // namespace occ
