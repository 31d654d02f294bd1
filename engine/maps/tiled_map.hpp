// Tiled multi-resolution OCC map files (docs/map-format.md): a multi-part tiled OpenEXR, part k
// holding level k of the mip chain (engine/maps/levels.hpp) in square ONE_LEVEL tiles. One part
// per level rather than OpenEXR's own mip levels, which must be exact 2:1 halvings of the image:
// a layout at twice the delta is not (a 16392-wide cross map's next level is 8200 wide, not
// 8196), and each level keeps its own full guard band. writeMap (map_file.hpp) writes them;
// openTileSource reads them tile by tile.
#pragma once

#include "engine/maps/map_file.hpp"
#include "engine/maps/tile_source.hpp"

#include <cstdint>
#include <exception>
#include <memory>
#include <string>

namespace occ {

// A power of two from 16 to 4096 (what TileSource and writeMap accept).
bool validTileSize(int tileSize);

// Opens any map as a tile source. A tiled map (MapHeader::tiled) of any size: only its headers
// and tile offset tables are read here (the tables are checked: every tile inside the file, the
// last one complete, so a truncated or header-only file is refused now); readTile decodes one
// tile with OpenEXR, safe from any number of threads at once (each concurrent call uses its own
// Imf::MultiPartInputFile: OpenEXR's reads go through a frame buffer set on the file, and hold
// the file's stream lock while decoding). A corrupt tile throws MapError naming the file, the
// level and the tile. Any other map (a scanline OCC map, a plain 2:1 EXR) is read whole
// (readMap with maxWholeBytes and progress) and served from memory (memoryTileSource, tiles of
// kDefaultTileSize); its name() is still the path. Throws MapError naming the file.
std::shared_ptr<const TileSource> openTileSource(const std::string& path,
                                                 std::int64_t maxWholeBytes = kDefaultMaxMapBytes,
                                                 const ProgressFn& progress = {});

// Every texel of one level of a source, assembled from its tiles (decoded in parallel, in rows
// of tiles; the fraction done is reported after each row from the calling thread). meta is the
// source's.
EnvMap readLevel(const TileSource& source, int level, const ProgressFn& progress = {});

namespace detail {
// Shared by map_file.cpp and tiled_map.cpp only.
inline constexpr const char* kAttrLayout = "occ:layout";
inline constexpr const char* kAttrDelta = "occ:delta";
inline constexpr const char* kAttrGuard = "occ:guard";
inline constexpr const char* kAttrVersion = "occ:formatVersion";
inline constexpr const char* kAttrSource = "occ:source";
inline constexpr const char* kAttrCreatedBy = "occ:createdBy";
inline constexpr const char* kAttrLevel = "occ:level";    // every part of a tiled map: its level
inline constexpr const char* kAttrLevels = "occ:levels";  // part 0: how many levels (parts)
inline constexpr const char* kAttrHeading = "occ:heading";            // double, degrees
inline constexpr const char* kAttrHorizonPitch = "occ:horizonPitch";  // double, degrees
inline constexpr const char* kAttrHorizonRoll = "occ:horizonRoll";    // double, degrees
inline constexpr const char* kAttrCoveredYaw = "occ:coveredYaw";      // v2d, degrees
inline constexpr const char* kAttrCoveredPitch = "occ:coveredPitch";  // v2d, degrees
// Sets OpenEXR's global thread count to the core count, once.
void initExrThreads();
// An exception's message without trailing newlines.
std::string what(const std::exception& e);
// The 32-bit little-endian integer at p (OpenEXR's byte order).
inline std::uint32_t littleEndian32(const char* p) {
  return std::uint32_t(std::uint8_t(p[0])) | std::uint32_t(std::uint8_t(p[1])) << 8 |
         std::uint32_t(std::uint8_t(p[2])) << 16 | std::uint32_t(std::uint8_t(p[3])) << 24;
}
}  // namespace detail

}  // namespace occ
