// OCC map files: one OpenEXR file per map, RGB half or float, with attributes that make it
// self-describing (docs/map-format.md): occ:layout, occ:delta, occ:guard, occ:formatVersion,
// occ:source, occ:createdBy. A plain EXR without occ:layout is read as an equirectangular
// (latlong, guard 0) map when its aspect is 2:1.
//
// Every error is a MapError whose message starts with the file's path. Reading checks the
// header's size against a memory budget before allocating anything, and survives truncated and
// corrupt files. Every write goes to a temporary file beside the target and is renamed over it,
// so a failed write never leaves a partial file.
#pragma once

#include "engine/io/file_error.hpp"
#include "engine/maps/env_map.hpp"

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
};

// Reads only the header (no pixels). Throws MapError on a missing, unreadable or corrupt file,
// a file that is not an OCC map nor a plain 2:1 RGB EXR, or attributes that disagree with the
// image size.
MapHeader readMapHeader(const std::string& path);

// True when path is an OpenEXR file carrying an occ:layout attribute (an OCC map); false for
// any other file, also a corrupt one (reading it then gives the precise error). Never throws.
bool isOccMapFile(const std::string& path);

// Reads a whole map of any layout. Refuses (before allocating) images whose float RGB form
// would exceed maxBytes. NaN/Inf texels are read as they are (see sanitizeTexels). Reports the
// fraction read (in bands of rows) from the calling thread.
EnvMap readMap(const std::string& path, std::int64_t maxBytes = kDefaultMaxMapBytes,
               const ProgressFn& progress = {});

// Writes map as OpenEXR (meta.pixelType picks half or float; PIZ compression) atomically:
// a temporary file beside `path`, then rename. Values beyond half's range are clamped to
// +-65504 when writing half (chooseMapPixelType says when that would happen). Reports the
// fraction written (in bands of rows) from the calling thread.
void writeMap(const EnvMap& map, const std::string& path, const ProgressFn& progress = {});

}  // namespace occ
