// What `occ view` opens: a tour file, or a single map wrapped in a one-node tour in memory (with
// the defaults a tour file gets when it sets nothing: docs/tour-format.md); and how the window
// streams its maps: one tile cache, frames that never wait for tiles (what is missing is drawn
// from a coarser level while it loads), neighbours opened in the background.
#pragma once

#include "engine/tour/node_cache.hpp"
#include "engine/tour/session.hpp"
#include "engine/tour/tour.hpp"

#include <cstdint>

#include <string>

namespace occ::viewer {

// A path ending in .yaml / .yml is a tour (loadTourOrThrow: TourError listing every problem);
// anything else is a map file, whose header is read to check it (std::runtime_error naming it).
// `startNode` non-empty makes that node the start (std::runtime_error "TOUR: no node 'x' (did you
// mean 'y'?)" when there is none).
Tour openTourOrMap(const std::string& path, const std::string& startNode = "");

// The one-node tour of a map file (no file access: the caller checks the map).
Tour singleMapTour(const std::string& mapPath);

// The window's node cache: maps open in the background, their tiles in `tiles`; budget for maps
// held whole (not tiled) memoryBytes.
NodeCacheOptions viewerCacheOptions(TileCache& tiles, std::int64_t memoryBytes);

// The window's session: frames never wait for tiles; every tile loaded by the end of a frame is
// shown in the next. reproducible (a run of --frames N): frames wait for their tiles as occ play's
// do, so a run gives the same frames on any machine.
SessionOptions viewerSessionOptions(int width, int height, bool reproducible);

}  // namespace occ::viewer
