#include "src/viewer/minimap.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace occ::viewer {

MiniMap layoutMiniMap(const Tour& tour) {
  MiniMap m;
  const int n = int(tour.nodes.size());
  m.nodes.resize(std::size_t(n));
  m.fromPositions = n > 0 && std::all_of(tour.nodes.begin(), tour.nodes.end(),
                                         [](const TourNode& t) { return t.position.has_value(); });
  if (m.fromPositions) {
    double x0 = 1e300, x1 = -1e300, z0 = 1e300, z1 = -1e300;
    for (const auto& t : tour.nodes) {
      x0 = std::min(x0, t.position->x), x1 = std::max(x1, t.position->x);
      z0 = std::min(z0, t.position->z), z1 = std::max(z1, t.position->z);
    }
    // One scale for both axes (a plan, not a stretched graph), centred in the square.
    const double span = std::max({x1 - x0, z1 - z0, 1e-9});
    const double ox = 0.5 - 0.5 * (x1 - x0) / span, oy = 0.5 - 0.5 * (z1 - z0) / span;
    for (int i = 0; i < n; ++i) {
      const auto& p = *tour.nodes[std::size_t(i)].position;
      // +Z is south, so it goes down the map: y grows with z.
      m.nodes[std::size_t(i)] = {ox + (p.x - x0) / span, oy + (p.z - z0) / span};
    }
  } else if (n > 1) {
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * std::numbers::pi * i / n;
      m.nodes[std::size_t(i)] = {0.5 + 0.5 * std::sin(a), 0.5 - 0.5 * std::cos(a)};
    }
  }
  for (int i = 0; i < n; ++i)
    for (const auto& h : tour.nodes[std::size_t(i)].hotspots) {
      if (!h.isLink() || h.targetIndex == i) continue;
      const std::pair<int, int> e{std::min(i, h.targetIndex), std::max(i, h.targetIndex)};
      if (std::find(m.edges.begin(), m.edges.end(), e) == m.edges.end()) m.edges.push_back(e);
    }
  return m;
}

double compassHeading(double viewYaw, double north) {
  const double h = wrapDegrees(viewYaw + north);
  return h < 0.0 ? h + 360.0 : h;
}

int miniMapNodeAt(const MiniMap& map, double x, double y, double radius) {
  int best = -1;
  double bestD = radius;
  for (int i = 0; i < int(map.nodes.size()); ++i) {
    const double d = std::hypot(map.nodes[std::size_t(i)].x - x, map.nodes[std::size_t(i)].y - y);
    if (d <= bestD) bestD = d, best = i;
  }
  return best;
}

}  // namespace occ::viewer
