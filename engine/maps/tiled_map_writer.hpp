// A tiled map file (engine/maps/tiled_map.hpp, docs/map-format.md) written from level 0 handed
// over in bands of rows, for maps whose level 0 does not fit in memory (a 32768-wide panorama's
// is 7.7 GiB as float). Each band's tiles are compressed and written as it arrives, and level 1
// is computed from the bands as they pass (NextLevelStream) into a scratch file. Then each
// coarser level is read back from its scratch band by band, its exact texels filled in,
// written, and streamed into the next level's scratch in turn, until a level is small enough
// to hold whole. Work overlaps: the next band is filled while this one's next-level rows are
// made and its tiles compressed (on OpenEXR's threads). The file is byte for byte the one
// writeMap writes of the same map.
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
// bands of level 0 as float (and as half, for a half map), a row of tiles as half and
// OpenEXR's tile buffers, and the streams' exact texels (NextLevelStream::bytesHeld); later a
// band of a coarser level as it is read back; a coarser level no larger than a band whole,
// with the next one. The levels' scratch files are not memory (the page cache holds them).
std::int64_t mapBandBytes(const Layout& layout, int bandRows, int tileSize);

// Writes the map of `layout` (guard kRenderGuard; MapError otherwise) and meta (meta.pixelType
// picks half or float, as writeMap) atomically to path, asking fill for level 0 band by band
// from row 0 (mapBandRows rows a band, the last one shorter), from one thread other than the
// caller's at a time, each call after the previous one returned. Memory: mapBandBytes. The
// coarser levels wait in scratch files beside path's temporary file (unlinked when made, so
// none is left behind), as half or float as stored, a quarter of level 0's size in all. Reports
// the fraction written from the calling thread (after each band, then each band or row of
// tiles of the coarser levels). tileSize: as writeMap.
void writeMapInBands(const Layout& layout, const MapMetadata& meta, const std::string& path,
                     const MapBandFn& fill, int bandRows, const ProgressFn& progress = {},
                     int tileSize = kDefaultTileSize);

}  // namespace occ
