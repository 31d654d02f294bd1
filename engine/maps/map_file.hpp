// OCC map files: one OpenEXR file per map, RGB half or float, with attributes that make it
// self-describing (docs/map-format.md): occ:layout, occ:delta, occ:guard, occ:formatVersion,
// occ:source, occ:createdBy. writeMap writes a multi-part tiled file, one part per mip level
// (engine/maps/levels.hpp), read tile by tile through openTileSource (engine/maps/tiled_map.hpp).
// Scanline maps written before tiles existed still read, and a plain EXR without occ:layout is
// read as an equirectangular (latlong, guard 0) map when its aspect is 2:1.
//
// Every error is a MapError whose message starts with the file's path. Reading checks the
// header's size against a memory budget before allocating anything, and survives truncated and
// corrupt files. Every write goes to a temporary file beside the target and is renamed over it,
// so a failed write never leaves a partial file.
#pragma once

#include "engine/io/file_error.hpp"
#include "engine/maps/env_map.hpp"
#include "engine/maps/tile_source.hpp"

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

namespace occ {

// The file error of the engine (engine/io/file_error.hpp): a map's errors are file errors.
using MapError = FileError;

inline constexpr int kMapFormatVersion = 1;
inline constexpr std::int64_t kDefaultMaxMapBytes = std::int64_t(1) << 30;  // 1 GiB

struct MapHeader {
  Layout layout;
  MapMetadata meta;               // meta.pixelType: the type on disk
  std::int64_t bytesInMemory = 0;  // the float RGB image once read (width * height * 12)
  int width = 0, height = 0;       // of the stored image
  bool isOccMap = false;           // false: a plain 2:1 EXR, read as latlong with guard 0
  // A tiled multi-resolution map (what writeMap writes): `levels` parts, part k holding level k
  // (levelLayouts(layout)[k]) in square tiles of tileSize texels. Otherwise (scanline maps, plain
  // EXRs, tiled files of other programs) tiled is false, tileSize 0 and levels 1: the file holds
  // level 0 only and is read whole.
  bool tiled = false;
  int tileSize = 0;
  int levels = 1;
};

// Reads only the headers (no pixels; of a tiled map every part's, checked against the level
// table levelLayouts gives). Throws MapError on a missing, unreadable or corrupt file, a file
// that is not an OCC map nor a plain 2:1 RGB EXR, or attributes that disagree with the image size.
MapHeader readMapHeader(const std::string& path);

// True when path is an OpenEXR file carrying an occ:layout attribute (an OCC map); false for
// any other file, also a corrupt one (reading it then gives the precise error). Never throws.
bool isOccMapFile(const std::string& path);

// Reads a whole map of any layout (of a tiled map, level 0). Refuses (before allocating) images
// whose float RGB form would exceed maxBytes. NaN/Inf texels are read as they are (see
// sanitizeTexels). Reports the fraction read (in bands of rows) from the calling thread.
EnvMap readMap(const std::string& path, std::int64_t maxBytes = kDefaultMaxMapBytes,
               const ProgressFn& progress = {});

// Writes map as a multi-part tiled OpenEXR atomically (a temporary file beside `path`, then
// rename): part k is level k of the mip chain, in tiles of tileSize texels (a power of two, 16 to
// 4096; MapError otherwise), every level with guard kRenderGuard (a map with another guard band is
// given that one first, withGuard). meta.pixelType picks half or float; values beyond half's range
// are clamped to +-65504 when writing half (chooseMapPixelType says when that would happen), and
// level k + 1 is nextLevel of level k as stored (rounded to half first), so that levels built
// from the stored level 0 equal the stored ones. Reports the fraction written (by texels, in rows
// of tiles) from the calling thread. The rvalue form rounds the map in place instead of copying
// it (a 16384-wide map is 2 GB as float).
void writeMap(const EnvMap& map, const std::string& path, const ProgressFn& progress = {},
              int tileSize = kDefaultTileSize);
void writeMap(EnvMap&& map, const std::string& path, const ProgressFn& progress = {},
              int tileSize = kDefaultTileSize);

}  // namespace occ
