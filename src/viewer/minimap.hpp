// The HUD's mini map of the tour graph, laid out without any drawing code (so it is tested): the
// nodes at their positions seen from above (north, -Z, up; east, +X, right) when every node has
// one, else on a circle in file order; the link hotspots as edges. And the compass's heading.
#pragma once

#include "engine/tour/tour.hpp"

#include <vector>

namespace occ::viewer {

struct MiniMap {
  struct Point {
    double x = 0.5, y = 0.5;  // in [0, 1] x [0, 1], y down; the aspect ratio of the plan kept
  };
  std::vector<Point> nodes;                 // per node, in tour order
  std::vector<std::pair<int, int>> edges;   // (from, to), each unordered pair once
  bool fromPositions = false;               // laid out by the nodes' positions
};

MiniMap layoutMiniMap(const Tour& tour);

// The HUD's compass: the world yaw the view faces (the view's yaw plus the node's north,
// docs/tour-format.md), in [0, 360): 0 north, 90 east.
double compassHeading(double viewYaw, double north);

// The node whose point is nearest to (x, y) within `radius` (same unit square), -1 none.
int miniMapNodeAt(const MiniMap& map, double x, double y, double radius);

}  // namespace occ::viewer
