// What the two writers of tiled map files share (tiled_map.cpp's writeMap, which has the whole
// map, and tiled_map_writer.cpp's band writer): the part headers, the tile rows, the coarser
// levels and the read-back check. Included by those two files only.
#pragma once

#include "engine/maps/env_map.hpp"
#include "engine/maps/map_file.hpp"

#include <Imath/half.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfMultiPartOutputFile.h>
#include <OpenEXR/ImfTiledOutputPart.h>

#include <cstddef>
#include <string>
#include <vector>

namespace occ::detail {

// What half stores: clamped to its range (the float -> half conversion would make a bright sun
// Inf), rounded to its 11 bits, in place, from every core.
void roundToHalf(float* p, std::size_t n);
// The same, keeping the halves too (n of them).
void roundToHalf(float* p, Imath::half* halves, std::size_t n);

// The headers of every part of the map whose level 0 is base (levelLayouts(base)).
std::vector<Imf::Header> levelHeaders(const Layout& base, const MapMetadata& meta, int tileSize);

// Rows y0 .. y0 + rows - 1 of a part (y0 a multiple of the tile size, rows too unless they end
// the image; src: w * 3 floats a row, already rounded when half) as whole rows of tiles.
// halves: scratch.
void writeTileRows(Imf::TiledOutputPart& part, const float* src, int y0, int rows, int w, bool half,
                   std::vector<Imath::half>& halves);
// The same of a half map's rows as half (w * 3 a row).
void writeTileRows(Imf::TiledOutputPart& part, const Imath::half* src, int y0, int rows, int w);

// Writes level `first` (as computed: it is rounded to half here when the map is half) and every
// coarser part of file, each nextLevel of the previous as stored. Progress: done + the texels
// written, over total.
void writeCoarserLevels(Imf::MultiPartOutputFile& file, EnvMap level, int first,
                        const ProgressFn& progress, double done, double total);

// Reads the written file's headers and tile tables back (OpenEXR cannot report a failure of
// its last writes): MapError naming path otherwise.
void checkWritten(const std::string& path, const std::string& tmp, int levels, int tileSize);

}  // namespace occ::detail
