#include "src/viewer/tour_source.hpp"

#include "engine/io/path.hpp"
#include "engine/maps/map_file.hpp"

#include <filesystem>
#include <stdexcept>

namespace fs = std::filesystem;

namespace occ::viewer {

Tour singleMapTour(const std::string& mapPath) {
  const fs::path abs = fs::absolute(fs::path(mapPath)).lexically_normal();
  Tour t;
  t.file = mapPath;
  t.dir = abs.parent_path().string();
  t.title = abs.filename().string();
  t.start = 0;
  TourNode n;
  n.id = abs.stem().string();
  n.title = abs.stem().string();
  n.map = abs.string();
  n.mapAsWritten = mapPath;
  n.limits = intersect(defaultTourLimits());
  n.view = applyLimits(defaultView(), n.limits);
  n.transition = defaultTransition();
  t.nodes.push_back(std::move(n));
  return t;
}

NodeCacheOptions viewerCacheOptions(TileCache& tiles, std::int64_t memoryBytes) {
  NodeCacheOptions o;
  o.budgetBytes = memoryBytes;
  o.tiles = &tiles;
  o.background = true;
  return o;
}

SessionOptions viewerSessionOptions(int width, int height, bool reproducible) {
  SessionOptions o;
  o.width = width;
  o.height = height;
  o.waitForTiles = reproducible;
  return o;
}

Tour openTourOrMap(const std::string& path, const std::string& startNode) {
  const std::string ext = lowerExtension(path);
  if (ext == ".yaml" || ext == ".yml") {
    Tour t = loadTourOrThrow(path);
    if (!startNode.empty()) {
      // resolveTourNode's message (with its "did you mean") for an unknown node, then the start.
      if (t.find(startNode) < 0) resolveTourNode(path, startNode);
      t.start = t.find(startNode);
    }
    return t;
  }
  readMapHeader(path);  // throws naming the file when it is not a readable map
  Tour t = singleMapTour(path);
  if (!startNode.empty() && startNode != t.nodes[0].id)
    throw std::runtime_error(path + ": a single map has one node, '" + t.nodes[0].id + "', not '" +
                             startNode + "'");
  return t;
}

}  // namespace occ::viewer
