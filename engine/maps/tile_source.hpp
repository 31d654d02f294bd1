// Where a streamed map's texels come from. A source describes a map's mip levels
// (engine/maps/levels.hpp: finest first, every level with guard kRenderGuard) cut into square
// tiles of tileSize() texels, and decodes one tile on request. Two kinds: a tiled OCC map file
// (not written yet: maps on disk are read whole), which reads each tile from disk when asked, and a
// map in memory (memoryTileSource: synthetic maps, tests, maps written before tiles existed).
#pragma once

#include "engine/maps/env_map.hpp"

#include <memory>
#include <string>
#include <vector>

namespace occ {

// Tile side, in texels, of maps written without --tile, and of memory sources by default.
inline constexpr int kDefaultTileSize = 64;

struct TileLevel {
  Layout layout;               // guard kRenderGuard
  int tilesX = 0, tilesY = 0;  // ceil(width / tileSize), ceil(height / tileSize)
};

class TileSource {
 public:
  virtual ~TileSource() = default;
  // For messages: the file's path, or what the map in memory came from.
  virtual const std::string& name() const = 0;
  virtual const MapMetadata& metadata() const = 0;
  // A power of two, 16 to 4096.
  virtual int tileSize() const = 0;
  // Finest first; never empty.
  virtual const std::vector<TileLevel>& levels() const = 0;
  // Decodes tile (tx, ty) of `level` into out: tileSize()^2 RGBA float texels, row-major, a row
  // every tileSize() * 4 floats; texels beyond the level's image are 0, alpha is 0. Safe to call
  // from several threads at once. Throws MapError (message starting with name()) when the texels
  // cannot be read.
  virtual void readTile(int level, int tx, int ty, float* out) const = 0;
};

// The tile grid of a level.
TileLevel tileLevel(const Layout& layout, int tileSize);

// A map in memory as a tile source: the map is given guard kRenderGuard (withGuard) and its
// levels are built with nextLevel, all held in memory; tiles are copied out of them. Throws
// std::invalid_argument when the pixel data does not match the layout or tileSize is not a power
// of two in [16, 4096].
std::shared_ptr<const TileSource> memoryTileSource(EnvMap map, int tileSize = kDefaultTileSize);

}  // namespace occ
