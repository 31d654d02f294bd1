// What `occ view` opens: a tour file, or a single map wrapped in a one-node tour in memory (with
// the defaults a tour file gets when it sets nothing: docs/tour-format.md).
#pragma once

#include "engine/tour/tour.hpp"

#include <string>

namespace occ::viewer {

// A path ending in .yaml / .yml is a tour (loadTourOrThrow: TourError listing every problem);
// anything else is a map file, whose header is read to check it (std::runtime_error naming it).
// `startNode` non-empty makes that node the start (std::runtime_error "TOUR: no node 'x' (did you
// mean 'y'?)" when there is none).
Tour openTourOrMap(const std::string& path, const std::string& startNode = "");

// The one-node tour of a map file (no file access: the caller checks the map).
Tour singleMapTour(const std::string& mapPath);

}  // namespace occ::viewer
