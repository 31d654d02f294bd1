// A tiled map file (engine/maps/tiled_map.hpp, docs/map-format.md) written from level 0 handed
// over in bands of rows, for maps whose level 0 does not fit in memory (a 32768-wide panorama's
// is 7.7 GiB as float). Each band's tiles are compressed and written as it arrives, and level 1
// is computed from the bands as they pass (NextLevelStream); the coarser levels follow at the
// end. Two threads of work overlap: the next band is filled while this one's level 1 rows are
// made and its tiles compressed (on OpenEXR's threads), and each coarser level is made while
// the one before is compressed. The file is byte for byte the one writeMap writes of the same
// map.
#pragma once

#include "engine/maps/env_map.hpp"
#include "engine/maps/map_file.hpp"
#include "engine/maps/tile_source.hpp"

#include <cstdint>
#include <functional>
#include <string>

namespace occ {

// Fills rows firstRow .. firstRow + rows - 1 of level 0 into rgb (width * 3 floats a row, in
// the order of the rows). Exceptions propagate out of writeMapInBands, which then leaves the
// previous file at the path untouched.
using MapBandFn = std::function<void(int firstRow, int rows, float* rgb)>;

// The rows a band of writeMapInBands holds: bandRows rounded up to a multiple of tileSize (at
// least one row of tiles), at most the layout's height.
int mapBandRows(const Layout& layout, int bandRows, int tileSize);

// The band rows (before mapBandRows) a writer within `budget` bytes asks for: bands of at most
// a sixteenth of the budget and 12 MiB as float (two are held; larger ones save nothing
// measurable), at least one row.
int bandRowsFor(const Layout& layout, std::int64_t budget);

// What writeMapInBands holds at most, in bytes, for bands of bandRows (mapBandRows) rows: two
// bands, level 1 whole and the tiles of a row being written, all as float.
std::int64_t mapBandBytes(const Layout& layout, int bandRows, int tileSize);

// Writes the map of `layout` (guard kRenderGuard; MapError otherwise) and meta (meta.pixelType
// picks half or float, as writeMap) atomically to path, asking fill for level 0 band by band
// from row 0 (mapBandRows rows a band, the last one shorter), from one thread other than the
// caller's at a time, each call after the previous one returned. Memory: two bands of level 0,
// level 1 RLE-compressed in memory as its rows are made (then, after the last band, whole as
// float: a quarter of level 0), plus the texels of level 1's guard ring and clover's diagonals,
// which are taken through the mapping from anywhere in level 0. Reports the
// fraction written from the calling thread (after each band, then each row of tiles of the
// coarser levels). tileSize: as writeMap.
void writeMapInBands(const Layout& layout, const MapMetadata& meta, const std::string& path,
                     const MapBandFn& fill, int bandRows, const ProgressFn& progress = {},
                     int tileSize = kDefaultTileSize);

}  // namespace occ
